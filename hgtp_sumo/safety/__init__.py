"""The safety envelope between every ego policy and SUMO, independent of any human model.

``rss`` -- safe distances (RSS closed form, exact minimum gap of two braking cars);
``envelope`` -- situation, check and proper response for one ego command.
The driver wrapper that applies it to a policy is :mod:`hgtp_sumo.policies.shield` (``with_safety``):
this layer works on commands and observations and knows no driver policy.
Parameters: :class:`hgtp_sumo.config.safety.SafetyConfig` (the scenario's ``safety:`` section).
"""

from .envelope import KINDS, Decision, SafetyEnvelope
from .rss import min_gap, rss_safe_distance

__all__ = ["KINDS", "Decision", "SafetyEnvelope", "min_gap", "rss_safe_distance"]
