# Dense three-lane highway: 1500 veh/h in each of three lanes, 20 % slower trucks
# (desired 23 m/s, cars 30 +- 2 m/s), SUMO's IDM + LC2013. highway3 is 2 km long, so the ego
# starts at s = 250 m after 80 s of traffic and must cover 1.5 km (not 2 km) without a collision
# it is part of. The tactical lane gains have one entry per lane (right, middle, left).
name: dense_highway3
description: Ego covers 1.5 km of a dense three-lane highway (1500 veh/h/lane, 20 % trucks).
simulation: {step_s: 0.1, duration_s: 120.0, seed: 0}
road:
  net: ../../sumo_nets/highway3.net.xml
  route: [h3a, h3b]
ego:
  id: ego
  start: {s_m: 250.0, lane: 1, speed_mps: 25.0}
  driver:
    type: hierarchical_3d
    tactical:
      preset: paper
      leader: {lane_gains: [1.0, 4.0, 4.0]}
      follower: {lane_gains: [1.0, 4.0, 4.0]}
traffic:
  warmup_s: 80.0
  flows:
    - {id: main, vehs_per_hour: 1500, lanes: [0, 1, 2]}
  truck_share: 0.2
  car: {desired_speed_mps: 30.0, desired_speed_dev_mps: 2.0}
  truck: {desired_speed_mps: 23.0, desired_speed_dev_mps: 1.0, length_m: 12.0, width_m: 2.5, max_speed_mps: 25.0,
          accel_mps2: 1.0, decel_mps2: 4.0, tau_s: 1.5}
success: {kind: distance, distance_m: 1500.0}
outputs: {plot: true, tripinfo: true, statistics: true}
