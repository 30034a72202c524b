# expect: route edge 'nope' not in net
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [merge, nope]}
ego: {id: ego, start: {s_m: 50.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 2, speed_mps: 30.0}, driver: {type: constant}}]
