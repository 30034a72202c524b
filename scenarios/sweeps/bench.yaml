# The fixed small sweep behind `hgtp-sumo bench batch`: 8 runs of a 15 s episode.
name: bench
scenarios: [../smoke.yaml]
grid:
  simulation.duration_s: [15.0]
seeds: {start: 0, count: 8}
perturb:
  humans.0.start.s_m: {uniform: [-3.0, 3.0]}
