# expect: route leaves the road's route after edge 'merge' (at 'out')
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge]}
ego: {id: ego, start: {s_m: 450.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [ramp, merge, out], start: {edge: ramp, lane: 0, pos_m: 100.0, speed_mps: 25.0}, driver: {type: constant}}]
