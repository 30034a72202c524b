# expect: is beyond the end of the road
name: bad
road: {net: ../../../sumo_nets/curved2.net.xml, from_edge: s0, to_edge: s4}
ego: {id: ego, start: {s_m: 2500.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}]
