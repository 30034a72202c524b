# expect: a vehicle route needs a route road
name: bad
road: {net: ../../../sumo_nets/highway2.net.xml}
ego: {id: ego, start: {s_m: 100.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [e0], start: {s_m: 150.0, lane: 0, speed_mps: 25.0}, driver: {type: constant}}]
