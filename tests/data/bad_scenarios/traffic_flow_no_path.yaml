# expect: traffic.flows.0.to_edge: no route from edge 'out' to edge 'ramp'
name: bad
simulation: {duration_s: 2.0, seed: 0}
road: {net: ../../../sumo_nets/onramp.net.xml, route: [in, merge, out]}
ego:
  id: ego
  start: {s_m: 150.0, lane: 0, speed_mps: 25.0}
  driver: {type: constant}
success: {kind: no_collision}
traffic: {flows: [{id: ramp, vehs_per_hour: 500.0, from_edge: out, to_edge: ramp}]}
