# Traffic sweep on the three-lane highway: dense_highway3 (1.5 km to cover) at two
# densities x five held-out seeds x the four ego drivers, the ego's start perturbed. A grid over
# ego.driver replaces the whole driver, so the planners repeat the three-lane lane_gains. 40 runs.
#   hgtp-sumo batch scenarios/sweeps/traffic_highway3.yaml --workers 1
name: traffic_highway3
description: "Dense three-lane highway: two densities x five held-out seeds x four ego drivers (40 runs)."
scenarios: [../traffic/dense_highway3.yaml]
grid:
  traffic.flows.0.vehs_per_hour: [1200.0, 1800.0]
  ego.driver:
    - {type: hierarchical_3d, tactical: {preset: paper, leader: {lane_gains: [1.0, 4.0, 4.0]}, follower: {lane_gains: [1.0, 4.0, 4.0]}}}
    - {type: hierarchical_4d, tactical: {preset: paper, leader: {lane_gains: [1.0, 4.0, 4.0]}, follower: {lane_gains: [1.0, 4.0, 4.0]}}}
    - {type: tactical, tactical: {preset: paper, leader: {lane_gains: [1.0, 4.0, 4.0]}, follower: {lane_gains: [1.0, 4.0, 4.0]}}}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}
seeds: {start: 1000, count: 5}
perturb:
  ego.start.s_m: {uniform: [-30.0, 30.0]}
  ego.start.speed_mps: {uniform: [-3.0, 3.0]}
timeout_s: 900
