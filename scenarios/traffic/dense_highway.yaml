# Dense two-lane highway: 1500 veh/h in each lane, 20 % trucks (desired 23 m/s, cars
# 30 +- 2 m/s), SUMO's IDM + LC2013 drive the background. Two minutes of traffic fill the 3 km road
# before the ego appears at s = 300 m in the right lane at the traffic's speed; it must cover 2 km
# without a collision it is part of. No listed human: the planner plays with the cars around it.
# Densities and ego drivers are swept by scenarios/sweeps/traffic.yaml.
name: dense_highway
description: Ego covers 2 km of a dense two-lane highway (1500 veh/h/lane, 20 % trucks).
simulation:
  step_s: 0.1
  duration_s: 150.0
  seed: 0
road:
  net: ../../sumo_nets/highway2long.net.xml
ego:
  id: ego
  start: {s_m: 300.0, lane: 0, speed_mps: 25.0}
  driver: {type: hierarchical_3d}
traffic:
  warmup_s: 120.0
  observe_radius_m: 150.0
  flows:
    - {id: main, vehs_per_hour: 1500, lanes: [0, 1]}
  arrival: poisson
  truck_share: 0.2
  car: {desired_speed_mps: 30.0, desired_speed_dev_mps: 2.0}
  truck: {desired_speed_mps: 23.0, desired_speed_dev_mps: 1.0, length_m: 12.0, width_m: 2.5, max_speed_mps: 25.0,
          accel_mps2: 1.0, decel_mps2: 4.0, tau_s: 1.5}
success: {kind: distance, distance_m: 2000.0}
outputs: {plot: true, tripinfo: true, statistics: true}
