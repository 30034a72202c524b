# expect: humans.0.start.speed_mps: speed_mps=33.0 is above the speed limit of lane 'ramp_0' (30 m/s)
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, start: {s_m: 450.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [ramp, merge, out], start: {edge: ramp, lane: 0, pos_m: 100.0, speed_mps: 33.0}, driver: {type: constant}}]
