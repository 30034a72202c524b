# expect: no route from edge 'out' to edge 'in'
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, from_edge: out, to_edge: in}
ego: {id: ego, start: {s_m: 50.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}]
