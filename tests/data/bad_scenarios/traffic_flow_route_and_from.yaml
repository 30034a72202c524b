# expect: traffic.flows.0.from_edge: give route or from_edge/to_edge, not both
name: bad
simulation: {duration_s: 2.0, seed: 0}
road: {net: ../../../sumo_nets/highway2long.net.xml}
ego:
  id: ego
  start: {s_m: 300.0, lane: 0, speed_mps: 25.0}
  driver: {type: constant}
success: {kind: no_collision}
traffic: {flows: [{id: main, vehs_per_hour: 1000.0, route: [highway], from_edge: highway, to_edge: highway}]}
