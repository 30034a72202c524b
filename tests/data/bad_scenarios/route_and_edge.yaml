# expect: road: Value error, give edge, or route, or from_edge and to_edge
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, edge: in, route: [in, merge]}
ego: {id: ego, start: {s_m: 50.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}]
