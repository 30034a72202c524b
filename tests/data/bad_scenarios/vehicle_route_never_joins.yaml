# expect: route ['in'] never joins the road's route (merge, out)
name: bad
road: {net: ../../../sumo_nets/onramp.net.xml, route: [merge, out]}
ego: {id: ego, start: {s_m: 50.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
humans: [{id: human, route: [in], start: {edge: in, lane: 0, pos_m: 500.0, speed_mps: 25.0}, driver: {type: sumo}}]
