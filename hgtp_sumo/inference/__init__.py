"""Online inference of the human model: a belief over hypotheses per human.

:mod:`hgtp_sumo.inference.belief` holds the likelihood of the human's observed motion under each
hypothesis' strategic table and the belief update. Used by the ``hierarchical_adaptive`` planner
(:mod:`hgtp_sumo.policies.adaptive`), which turns the belief into its terminal value.
"""

from .belief import Belief, HumanTracker, HypothesisModel, MapTracker, StepLikelihood, step_likelihood

__all__ = ["Belief", "HumanTracker", "HypothesisModel", "MapTracker", "StepLikelihood", "step_likelihood"]
