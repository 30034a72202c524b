# expect: route edge 'slip' not in net
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, route: [slip, merge, out], start: {s_m: 650.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 620.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}]
