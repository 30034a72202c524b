# expect: lane 2 does not exist; at s=100 m the road has lanes 0..1
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, start: {s_m: 100.0, lane: 2, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}]
