# expect: humans.0.start.edge: edge 'in' is not on the vehicle's route (ramp, merge, out)
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, start: {s_m: 450.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [ramp, merge, out], start: {edge: in, lane: 0, pos_m: 300.0, speed_mps: 25.0}, driver: {type: sumo}}]
