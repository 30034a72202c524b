# On-ramp merge robustness with the start ON the ramp: the hierarchical 3D AV on the ramp edge of
# scenarios/onramp_from_ramp.yaml, start position within +-10 m, its speed 0..2 m/s below the
# ramp's 30 m/s limit (SUMO refuses a departure above it), the human's speed within +-2 m/s, 20 seeds.
# hgtp-sumo batch scenarios/sweeps/onramp_from_ramp.yaml
name: onramp_from_ramp
description: "On-ramp merge robustness from the ramp: 20 perturbed starts of the 3D ego on the ramp edge."
scenarios: [../onramp_from_ramp.yaml]
seeds: {start: 0, count: 20}
perturb:
  ego.start.pos_m: {uniform: [-10.0, 10.0]}
  ego.start.speed_mps: {uniform: [-2.0, 0.0]}
  humans.0.start.speed_mps: {uniform: [-2.0, 2.0]}
