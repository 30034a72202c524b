# expect: route edges 'ramp' and 'out' are not connected (the route leaves the net)
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego: {id: ego, start: {s_m: 650.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [ramp, out], start: {edge: ramp, lane: 0, pos_m: 100.0, speed_mps: 25.0}, driver: {type: sumo}}]
