# expect: traffic.flows.1.truck_share: Input should be less than or equal to 1
name: bad
simulation: {duration_s: 2.0, seed: 0}
road: {net: ../../../sumo_nets/highway2long.net.xml}
ego:
  id: ego
  start: {s_m: 300.0, lane: 0, speed_mps: 25.0}
  driver: {type: constant}
success: {kind: no_collision}
traffic: {flows: [{id: main, vehs_per_hour: 1000.0}, {id: slow, vehs_per_hour: 200.0, truck_share: 1.5}]}
