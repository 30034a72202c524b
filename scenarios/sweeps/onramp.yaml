# On-ramp merge robustness: the hierarchical 3D AV in the ending acceleration lane, start position
# within +-3 m and both speeds within +-2 m/s of scenarios/onramp_merge.yaml, 20 seeds, against the
# paper's simulated human. hgtp-sumo batch scenarios/sweeps/onramp.yaml
name: onramp
description: "On-ramp merge robustness: 20 perturbed starts of the 3D ego in the ending acceleration lane."
scenarios: [../onramp_merge.yaml]
seeds: {start: 0, count: 20}
perturb:
  ego.start.pos_m: {uniform: [-3.0, 3.0]}
  ego.start.speed_mps: {uniform: [-2.0, 2.0]}
  humans.0.start.speed_mps: {uniform: [-2.0, 2.0]}
