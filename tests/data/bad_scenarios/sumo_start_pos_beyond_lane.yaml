# expect: ego.start.pos_m: pos_m=500 is beyond lane 'merge_0'
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [merge, out]}
ego: {id: ego, start: {edge: merge, lane: 0, pos_m: 500.0, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}]
