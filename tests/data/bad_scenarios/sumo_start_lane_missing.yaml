# expect: ego.start.lane: lane 3 does not exist on edge 'merge' (lanes 0..2)
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [merge, out]}
ego: {id: ego, start: {edge: merge, lane: 3, pos_m: 10.0, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}]
