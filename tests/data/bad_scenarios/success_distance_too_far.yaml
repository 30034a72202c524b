# expect: success.distance_m: the ego cannot cover 5000 m
name: bad
simulation: {duration_s: 2.0, seed: 0}
road: {net: ../../../sumo_nets/highway2long.net.xml}
ego:
  id: ego
  start: {s_m: 300.0, lane: 0, speed_mps: 25.0}
  driver: {type: constant}
success: {kind: distance, distance_m: 5000.0}
traffic: {flows: [{id: main, vehs_per_hour: 1000.0}]}
