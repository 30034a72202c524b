# The fixed small sweep behind `hgtp-sumo bench batch`: 8 runs of the paper's 15 s overtaking
# (hierarchical_3d vs the optimizer human), start gap perturbed by seed.
name: bench
description: "The fixed 8-run overtaking sweep behind `hgtp-sumo bench batch`."
scenarios: [../overtaking.yaml]
seeds: {start: 0, count: 8}
perturb:
  ego.start.s_m: {uniform: [-3.0, 3.0]}
