"""Tactical level (Fisac et al. 2019, Sec. III-C): a short-horizon two-car trajectory game.

Named reward terms with analytic gradients (``terms``), the two-car problem with adjoint
gradients (``problem``), best response / IBR / nested solves and the influence term (``solve``,
``lbfgs``), initial plans (``inits``), the safe fallback (``fallback``) and the receding-horizon
planner with deadline and warm start (``planner``). ``leader`` = the AV, ``follower`` = the human
(as modelled by the AV). Import from the submodules; this package has no import-time work.
"""
