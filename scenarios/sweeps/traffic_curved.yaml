# Traffic sweep on the S-bend: dense_curved (curved2, radius 300 m, 1.5 km to cover) at
# two densities x five held-out seeds x the four ego drivers, the ego's start perturbed. 40 runs.
#   hgtp-sumo batch scenarios/sweeps/traffic_curved.yaml --workers 1
name: traffic_curved
description: "Dense traffic on the S-bend: two densities x five held-out seeds x four ego drivers (40 runs)."
scenarios: [../traffic/dense_curved.yaml]
grid:
  traffic.flows.0.vehs_per_hour: [1200.0, 1800.0]
  ego.driver:
    - {type: hierarchical_3d}
    - {type: hierarchical_4d}
    - {type: tactical}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}
seeds: {start: 1000, count: 5}
perturb:
  ego.start.s_m: {uniform: [-30.0, 30.0]}
  ego.start.speed_mps: {uniform: [-3.0, 3.0]}
timeout_s: 900
