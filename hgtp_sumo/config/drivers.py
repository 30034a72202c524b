"""Driver configurations: one model per driver ``type``, joined in a discriminated union.

A driver's ``type`` picks the policy that ``policies.build`` constructs; the other keys are that
policy's parameters (SI units, suffixed). Adding a driver = one model here + one registry entry in
``policies/registry.py``.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union, get_args

from pydantic import Field, model_validator

from .base import Seq, Strict


class ConstantDriver(Strict):
    """Keeps its lane and its initial speed, driven externally (the simplest baseline ego)."""

    type: Literal["constant"]


class ProfilePoint(Strict):
    """From ``t_s`` on, drive at ``speed_mps`` in ``lane`` (None: keep the current target lane)."""

    t_s: float = Field(ge=0.0)
    speed_mps: float = Field(ge=0.0, le=70.0)
    lane: int | None = Field(default=None, ge=0)


class ScriptedDriver(Strict):
    """Externally driven scripted vehicle.

    Constant speed and lane (``speed_mps``/``lane``; None keeps the initial values), or a
    time-indexed ``profile``. Speed changes are tracked with at most ``max_accel_mps2``; lane
    changes follow a smooth quintic lateral profile lasting ``lane_change_duration_s``.
    """

    type: Literal["scripted"]
    speed_mps: float | None = Field(default=None, ge=0.0, le=70.0)
    lane: int | None = Field(default=None, ge=0)
    profile: Seq[ProfilePoint] = ()
    max_accel_mps2: float = Field(default=2.5, gt=0.0, le=10.0)
    lane_change_duration_s: float = Field(default=2.0, ge=0.5, le=10.0)

    @model_validator(mode="after")
    def _profile_sorted(self) -> "ScriptedDriver":
        times = [p.t_s for p in self.profile]
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError("profile times t_s must be strictly increasing")
        return self


class SumoDriver(Strict):
    """SUMO's own driver model: a car-following model with LC2013 lane changing.

    Parameters map one-to-one onto vType attributes; ``sigma`` defaults to 0 (deterministic).
    """

    type: Literal["sumo"]
    car_following_model: Literal["Krauss", "IDM", "EIDM"] = "IDM"
    accel_mps2: float = Field(default=2.6, gt=0.0, le=10.0)
    decel_mps2: float = Field(default=4.5, gt=0.0, le=15.0)
    emergency_decel_mps2: float = Field(default=9.0, gt=0.0, le=20.0)
    tau_s: float = Field(default=1.0, gt=0.0, le=5.0)
    min_gap_m: float = Field(default=2.5, ge=0.0, le=20.0)
    max_speed_mps: float = Field(default=40.0, gt=0.0, le=70.0)
    desired_speed_mps: float | None = Field(default=None, gt=0.0, le=70.0)
    sigma: float = Field(default=0.0, ge=0.0, le=1.0)
    lc_strategic: float = Field(default=1.0, ge=-1.0)
    lc_cooperative: float = Field(default=1.0, ge=-1.0, le=1.0)
    lc_speed_gain: float = Field(default=1.0, ge=0.0)
    lc_keep_right: float = Field(default=1.0, ge=0.0)
    lane_changing: bool = True


DriverConfig = Annotated[
    Union[ConstantDriver, ScriptedDriver, SumoDriver],
    Field(discriminator="type"),
]

#: Tags of the union, stripped from error paths (pydantic inserts them into ``loc``).
DRIVER_TAGS: frozenset[str] = frozenset(
    get_args(model.model_fields["type"].annotation)[0] for model in get_args(get_args(DriverConfig)[0])
)
