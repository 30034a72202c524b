# Dense traffic on the S-bend two-lane highway: curved2 (arcs of radius 300 m, five
# edges, 2 km), 1500 veh/h/lane, 20 % trucks. The ego starts at s = 200 m after 80 s of traffic
# and must cover 1.5 km (the net is 2 km long) without a collision it is part of.
name: dense_curved
description: Ego covers 1.5 km of dense traffic on the S-bend (1500 veh/h/lane, 20 % trucks).
simulation: {step_s: 0.1, duration_s: 120.0, seed: 0}
road:
  net: ../../sumo_nets/curved2.net.xml
  from_edge: s0
  to_edge: s4
ego:
  id: ego
  start: {s_m: 200.0, lane: 0, speed_mps: 25.0}
  driver: {type: hierarchical_3d}
traffic:
  warmup_s: 80.0
  flows:
    - {id: main, vehs_per_hour: 1500, lanes: [0, 1]}
  truck_share: 0.2
  car: {desired_speed_mps: 30.0, desired_speed_dev_mps: 2.0}
  truck: {desired_speed_mps: 23.0, desired_speed_dev_mps: 1.0, length_m: 12.0, width_m: 2.5, max_speed_mps: 25.0,
          accel_mps2: 1.0, decel_mps2: 4.0, tau_s: 1.5}
success: {kind: distance, distance_m: 1500.0}
outputs: {plot: true, tripinfo: true, statistics: true}
