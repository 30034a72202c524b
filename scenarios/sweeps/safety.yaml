# Safety sweep of the envelope: the paper's five scenarios x every ego planner x four
# kinds of human -- two of them SUMO's own drivers, one changing lanes on its own -- from starts
# perturbed well beyond the robustness sweep (start gap +-6 m, both speeds +-3 m/s), seeds never
# used for tuning. Target: 0 ego-caused collisions (metrics.json safety.ego_caused_collisions).
#   hgtp-sumo batch scenarios/sweeps/safety.yaml --workers 2      (320 runs)
name: safety
description: "The safety envelope: five scenarios x every planner x four humans, widely perturbed held-out starts."
scenarios: [../easy_merge.yaml, ../hard_merge.yaml, ../overtaking.yaml, ../far_overtaking.yaml, ../overtaking_slow_human.yaml]
grid:
  ego.driver:
    - {type: tactical}
    - {type: tactical_long}
    - {type: hierarchical_3d}
    - {type: hierarchical_4d}
  humans.0.driver:
    - {type: optimizer}
    - {type: boltzmann, strategic: {preset: paper_4d}}
    - {type: sumo, car_following_model: Krauss, desired_speed_mps: 36.0, lane_changing: true}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 36.0, lane_changing: false}
seeds: {start: 9100, count: 4}
perturb:
  ego.start.s_m: {uniform: [-6.0, 6.0]}
  ego.start.speed_mps: {uniform: [-3.0, 3.0]}
  humans.0.start.speed_mps: {uniform: [-3.0, 3.0]}
timeout_s: 300
