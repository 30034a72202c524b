"""The safety envelope between every ego policy and SUMO (issue 14), independent of any human model.

``rss`` -- safe distances (RSS closed form, exact minimum gap of two braking cars);
``envelope`` -- situation, check and proper response for one ego command;
``shield`` -- the driver wrapper that applies it (``with_safety``).
Parameters: :class:`hgtp_sumo.config.safety.SafetyConfig` (the scenario's ``safety:`` section).
"""

from .envelope import KINDS, Decision, SafetyEnvelope
from .rss import min_gap, rss_safe_distance
from .shield import ShieldedPolicy, with_safety

__all__ = ["KINDS", "Decision", "SafetyEnvelope", "ShieldedPolicy", "min_gap", "rss_safe_distance", "with_safety"]
