# Traffic sweep with SUMO's default drivers around the ego: the background cars and trucks
# are SUMO's Krauss with its default driver imperfection sigma = 0.5 (random braking of up to
# sigma * accel each step; every other sweep uses sigma 0), on seeds 3000-3004 never used for
# development or diagnosis, the ego's start perturbed wider than anywhere else (+-100 m along the
# road, +-5 m/s), two densities x the four ego drivers: 40 runs.
#   hgtp-sumo batch scenarios/sweeps/traffic_imperfect.yaml --workers 1
name: traffic_imperfect
description: Dense highway among SUMO's default imperfect Krauss drivers (sigma 0.5), held-out seeds.
scenarios: [../traffic/dense_highway.yaml]
grid:
  traffic.flows.0.vehs_per_hour: [1200.0, 1800.0]
  traffic.car.car_following_model: [Krauss]
  traffic.car.sigma: [0.5]
  traffic.truck.car_following_model: [Krauss]
  traffic.truck.sigma: [0.5]
  ego.driver:
    - {type: hierarchical_3d}
    - {type: hierarchical_4d}
    - {type: tactical}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}
seeds: {start: 3000, count: 5}
perturb:
  ego.start.s_m: {uniform: [-100.0, 100.0]}
  ego.start.speed_mps: {uniform: [-5.0, 5.0]}
timeout_s: 900
