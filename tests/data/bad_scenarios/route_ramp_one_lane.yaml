# expect: no lane of edge 'ramp' leads on to 'merge'
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, from_edge: ramp, to_edge: out}
ego: {id: ego, start: {s_m: 50.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 80.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}]
