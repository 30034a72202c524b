# Robustness of the outcomes to the start (the authors' outcomes flipped with their initialisation
# scheme; ours must not): the hard merge and the overtaking, with the ego's start gap within +-3 m
# and both start speeds within +-2 m/s of the paper's, 20 seeds each, against the paper's simulated
# human and against SUMO's own IDM driver (desired speed 34 m/s: SUMO refuses a departure above a
# vehicle's top speed, and her start is up to 34 m/s). hgtp-sumo batch scenarios/sweeps/robustness.yaml
# (320 runs: 4 planners x 2 humans x 2 scenarios x 20 seeds).
name: robustness
description: Hard merge and overtaking from perturbed starts, against the paper's human and SUMO's IDM.
scenarios: [../hard_merge.yaml, ../overtaking.yaml]
grid:
  ego.driver:
    - {type: tactical}
    - {type: hierarchical_3d}
    - {type: hierarchical_4d}
    - {type: hierarchical_adaptive}
  humans.0.driver:
    - {type: optimizer}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 34.0, lane_changing: false}
seeds: {start: 0, count: 20}
perturb:
  ego.start.s_m: {uniform: [-3.0, 3.0]}
  ego.start.speed_mps: {uniform: [-2.0, 2.0]}
  humans.0.start.speed_mps: {uniform: [-2.0, 2.0]}
timeout_s: 300
