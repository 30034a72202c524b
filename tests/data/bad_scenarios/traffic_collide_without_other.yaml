# expect: faults.0.other: must name the other vehicle of a collide fault
name: bad
simulation: {duration_s: 2.0, seed: 0}
road: {net: ../../../sumo_nets/highway2long.net.xml}
ego:
  id: ego
  start: {s_m: 300.0, lane: 0, speed_mps: 25.0}
  driver: {type: constant}
success: {kind: no_collision}
traffic: {flows: [{id: main, vehs_per_hour: 1000.0}]}
faults: [{kind: collide, at_s: 1.0, vehicle: main.3}]
