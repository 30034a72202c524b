# Traffic sweep on seeds, starts and background drivers never used for tuning: the dense
# two-lane highway at two densities x SUMO's IDM or Krauss for the background cars (the courtesy
# criterion was designed on IDM followers) x five held-out seeds x the four ego drivers, the ego's
# start perturbed (+-50 m along the road, +-3 m/s). 80 runs.
#   hgtp-sumo batch scenarios/sweeps/traffic_heldout.yaml --workers 1
name: traffic_heldout
description: "Dense highway on held-out seeds and background drivers (IDM or Krauss): 80 runs."
scenarios: [../traffic/dense_highway.yaml]
grid:
  traffic.flows.0.vehs_per_hour: [1200.0, 1800.0]
  traffic.car.car_following_model: [IDM, Krauss]
  ego.driver:
    - {type: hierarchical_3d}
    - {type: hierarchical_4d}
    - {type: tactical}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}
seeds: {start: 1000, count: 5}
perturb:
  ego.start.s_m: {uniform: [-50.0, 50.0]}
  ego.start.speed_mps: {uniform: [-3.0, 3.0]}
timeout_s: 900
