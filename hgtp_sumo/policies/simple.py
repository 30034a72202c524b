"""The simplest drivers: ``constant`` (keeps its lane and speed) and the marker for SUMO-driven
vehicles.

``constant`` integrates ``s(t + dt) = s(t) + v0 * dt`` at its initial lateral position ``d0`` (the
lane centre when the scenario gives a lane) with heading 0 and speed ``v0``: the baseline ego that
neither plans nor reacts (as an ego behind the safety envelope, ``v0`` becomes the speed the
envelope left it at after an intervention). ``sumo`` is only a marker: SUMO's car-following and
LC2013 models move that vehicle with the vType built from its
:class:`~hgtp_sumo.config.drivers.SumoDriver` (``sim/vtypes.py``), and the episode loop never asks
it to act.
"""

from __future__ import annotations

from types import MappingProxyType

from ..config.scenario import Scenario, VehicleConfig
from ..road import Road
from ..types import Command, Observation

# Shared empty predictions; Command's fields are passed positionally on the per-step path.
_NONE = MappingProxyType({})


class ConstantPolicy:
    """Keeps the initial lateral position ``d_m`` [m] and speed ``speed_mps`` [m/s], heading 0."""

    driven_by_sumo = False

    def __init__(self, vehicle_id: str, d_m: float, speed_mps: float):
        self.vehicle_id = vehicle_id
        self.d_m = float(d_m)
        self.speed_mps = float(speed_mps)
        self._dt = 0.0

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario) -> "ConstantPolicy":
        """Policy of ``vehicle`` (its start lane/d and speed) in ``scenario``."""
        return cls(vehicle.id, scenario.start_d(vehicle), vehicle.start.speed_mps)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        self._dt = float(dt_s)

    def executed(self, cmd: Command) -> None:
        """Hook of the safety envelope: ``cmd`` replaced this driver's last command; from now on it
        keeps the speed it was left at (it never accelerates on its own)."""
        self.speed_mps = float(cmd.speed_mps)

    def act(self, obs: Observation) -> Command:
        """Target at t + dt: ``[s + v0 dt, d0, 0, v0]``."""
        me = obs.vehicles[self.vehicle_id]
        v = self.speed_mps
        return Command(me.s_m + v * self._dt, self.d_m, 0.0, v, 0.0, 0.0, None, _NONE, None)


class SumoDrivenPolicy:
    """Marker for a vehicle driven by SUMO's own driver model; never asked to act."""

    driven_by_sumo = True

    def __init__(self, vehicle_id: str):
        self.vehicle_id = vehicle_id

    @classmethod
    def from_config(cls, vehicle: VehicleConfig, scenario: Scenario) -> "SumoDrivenPolicy":
        return cls(vehicle.id)

    def reset(self, road: Road, dt_s: float, seed: int) -> None:
        pass

    def act(self, obs: Observation) -> Command:
        raise RuntimeError(f"vehicle '{self.vehicle_id}' is driven by SUMO; its policy is never asked to act")
