# expect: humans.0.start.s_m: s_m=300 is not on the vehicle's route
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, start: {s_m: 450.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [ramp, merge, out], start: {s_m: 300.0, lane: 0, speed_mps: 25.0}, driver: {type: sumo}}]
