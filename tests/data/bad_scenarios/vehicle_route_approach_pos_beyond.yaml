# expect: humans.0.start.pos_m: pos_m=400 is beyond lane 'ramp_0'
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, start: {s_m: 450.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [ramp, merge, out], start: {edge: ramp, lane: 0, pos_m: 400.0, speed_mps: 25.0}, driver: {type: sumo}}]
