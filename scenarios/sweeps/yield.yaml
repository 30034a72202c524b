# Does the planner make a human who does yield actually yield? The `boltzmann` human
# samples her actions from the paper's 4D game (she may move over when the AV closes in); the
# hierarchical_4d planner expects exactly that human, the adaptive planner has to infer it.
# Whether she yielded is read from each run's metrics.json (her lane changes).
# hgtp-sumo batch scenarios/sweeps/yield.yaml   (40 runs)
name: yield
description: Does the planner make a yielding (Boltzmann) human yield? 4D and adaptive planners.
scenarios: [../hard_merge.yaml, ../overtaking.yaml]
grid:
  ego.driver:
    - {type: hierarchical_4d}
    - {type: hierarchical_adaptive}
  humans.0.driver:
    - {type: boltzmann, strategic: {preset: paper_4d}}
seeds: {start: 0, count: 10}
perturb:
  ego.start.s_m: {uniform: [-3.0, 3.0]}
  ego.start.speed_mps: {uniform: [-2.0, 2.0]}
  humans.0.start.speed_mps: {uniform: [-2.0, 2.0]}
timeout_s: 300
