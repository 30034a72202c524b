"""Metrics and plots of episodes: pure functions of an :class:`~hgtp_sumo.types.EpisodeLog`.

``compute(log, success)`` measures an episode by our own geometry (collisions, gaps, TTC, lane
changes, the success predicate, ego kinematics, planner timing); SUMO's collision list is only
recorded beside it. ``plots`` draws runs with matplotlib's Agg backend; matplotlib is imported
inside the plotting functions, so importing this package stays cheap.
"""

from .episode import (
    Collision,
    EgoHumanMetrics,
    EpisodeMetrics,
    LaneChange,
    ReplanStats,
    SumoCollision,
    compute,
    lane_index,
)
from .plots import animate_run, plot_run, plot_trajectory

__all__ = [
    "Collision",
    "EgoHumanMetrics",
    "EpisodeMetrics",
    "LaneChange",
    "ReplanStats",
    "SumoCollision",
    "animate_run",
    "compute",
    "lane_index",
    "plot_run",
    "plot_trajectory",
]
