# expect: road.route: the route has only 1 lane(s) from s=0 m (edge 'ramp')
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [ramp, merge]}
ego: {id: ego, start: {s_m: 330.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, start: {s_m: 360.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}]
