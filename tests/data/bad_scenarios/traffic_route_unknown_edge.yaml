# expect: traffic.route_files.0: unknown_edge.rou.xml line 3: route 'r' names edge(s) nowhere that the net does not have
name: bad
simulation: {duration_s: 2.0, seed: 0}
road: {net: ../../../sumo_nets/highway2long.net.xml}
ego:
  id: ego
  start: {s_m: 300.0, lane: 0, speed_mps: 25.0}
  driver: {type: constant}
success: {kind: no_collision}
traffic: {route_files: [../bad_routes/unknown_edge.rou.xml]}
