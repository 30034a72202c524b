"""The scene: what a planner sees -- itself, the partner it plays the game with, and up to K other
cars with predictions (docs/design.md, 'Scene'). One type shared by the planners, the model humans,
metrics and plots.

- :mod:`.model`: :class:`Scene` and :func:`build_scene` (an observation -> a scene);
- :mod:`.partner`: the partner rule with hysteresis (:class:`PartnerSelector`);
- :mod:`.predict`: the others' predictions (constant velocity, IDM car-following; numba kernels).
- :mod:`.log`: the scene a planning car saw at a step, rebuilt from an episode log
  (:func:`~.log.logged_scene`), and the whole episode as arrays (:func:`~.log.scene_track`);
  what the scene metrics (``metrics/scene.py``) and the plots read.

Import from the submodules; this package has no import-time work.
"""
