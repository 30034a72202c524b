"""The scene: what a planner sees -- itself, the partner it plays the game with, and up to K other
cars with predictions (DESIGN.md, "scene"). One type shared by the planners, the model humans,
metrics and plots.

- :mod:`.model`: :class:`Scene` and :func:`build_scene` (an observation -> a scene);
- :mod:`.partner`: the partner rule with hysteresis (:class:`PartnerSelector`);
- :mod:`.predict`: the others' predictions (constant velocity, IDM car-following; numba kernels).

Import from the submodules; this package has no import-time work.
"""
