"""Running scenarios: one run (:mod:`.run`), a sweep of runs in child processes (:mod:`.batch`),
and the run folder both write and read back (:mod:`.run_folder`: ``trajectory.csv``,
``episode.npz``, ``metrics.json``, the atomic writes). Nothing is imported here: each module is
imported where it is used.
"""
