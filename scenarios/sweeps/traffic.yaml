# Traffic sweep: the dense two-lane highway at three densities x five seeds x four ego
# drivers -- the hierarchical planners, the tactical baseline and SUMO's own driver (IDM + LC2013,
# desired 30 m/s like the background cars: the baseline a SUMO user would pick) -- 60 runs.
# The seed draws the traffic (arrivals, desired speeds, trucks). hgtp-sumo batch scenarios/sweeps/traffic.yaml --workers 1
name: traffic
description: "Dense two-lane highway: three densities x five seeds x four ego drivers (60 runs)."
scenarios: [../traffic/dense_highway.yaml]
grid:
  traffic.flows.0.vehs_per_hour: [1200.0, 1500.0, 1800.0]
  ego.driver:
    - {type: hierarchical_3d}
    - {type: hierarchical_4d}
    - {type: tactical}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}
seeds: {start: 0, count: 5}
timeout_s: 900
