# expect: ego.start.edge: edge 'ramp' is not on the road's route
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [merge, out]}
ego: {id: ego, start: {edge: ramp, lane: 0, pos_m: 10.0, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}]
