"""The one protocol every driver implements, AV planners and human models alike.

Per simulation step the episode loop builds an :class:`~hgtp_sumo.types.Observation` and calls
``act`` on every externally driven vehicle's policy, the ego first, so a human model can read the
ego's command (its plan and its prediction of her) from ``obs.commands``. A policy with
``driven_by_sumo = True`` is never asked to act: SUMO's own driver model moves that vehicle, with
the vType parameters of its driver config.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from ..road import Road
from ..types import Command, Observation


@runtime_checkable
class DriverPolicy(Protocol):
    """A driver of one vehicle.

    ``reset`` is called once before the first step with the road, the simulation step [s] and the
    episode seed (policies that sample draw from their own generator seeded by it, so a scenario
    and seed give one trajectory). ``act`` returns the target pose and speed for the next step.
    """

    vehicle_id: str
    driven_by_sumo: bool

    def reset(self, road: Road, dt_s: float, seed: int) -> None: ...

    def act(self, obs: Observation) -> Command: ...
