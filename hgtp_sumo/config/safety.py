"""The ``safety:`` section: parameters of the safety envelope between the ego's planner and SUMO.

The envelope (:mod:`hgtp_sumo.safety`) checks every ego command against *non-cooperative*
predictions of the cars around it -- never the planner's own model of them -- with the
responsibility-sensitive-safety (RSS) longitudinal criterion of Shalev-Shwartz, Shammah and
Shashua (2017), and replaces unsafe commands by the least intrusive safe one. All quantities are
SI; decelerations are positive magnitudes.

Defaults, and why each is defensible in highway traffic:

- ``response_time_s = 0.2``: the controller decides every 0.1 s and SUMO executes the command one
  step later; 0.2 s covers one decision period plus one step of execution.
- ``ego_emergency_decel_mps2 = 8.0``: full ABS braking of a passenger car on dry asphalt
  (~0.8 g). It is the envelope's to use, even though the planners' comfort bounds are 2.5 m/s^2.
- ``comfort_decel_mps2 = 2.5``: the planners' own bound; the first braking stage of a response,
  and the most the ego is assumed to brake when a car is behind it.
- ``other_max_decel_mps2 = 8.0``: a car ahead brakes no harder than the ego can (RSS's
  ``b_max`` of the front car); with equal values the RSS closed form is exact.
- ``other_response_time_s = 1.0``, ``other_accel_mps2 = 1.5``, ``other_min_decel_mps2 = 4.0``: a car
  in the target lane *behind* the ego, which the ego enters in front of, may keep accelerating for
  a human's reaction time of 1 s, then brakes at least moderately (RSS's ``rho``, ``a_max`` and
  ``b_min`` of the rear car).
- ``min_gap_m = 1.0``: bumper-to-bumper distance that must remain when everybody has stopped
  (or when the gap stops shrinking).
- ``lateral_margin_m = 0.2`` and ``lateral_decel_mps2 = 4.0``: two footprints "share a lane" when
  their lateral extents, the ego's widened by its lateral stopping distance
  ``v_lat * response_time + v_lat^2 / (2 lateral_decel)`` toward where it is moving (the other's
  by ``v_lat * response_time``: it is predicted to keep its lane), come closer than the margin.
  This is the lateral gate: a lane change starts only when the longitudinal criterion holds to
  the cars it would share a lane with. 4 m/s^2 (0.4 g) is a firm but controlled evasive
  manoeuvre; an aborted lane change steers back with at most this lateral acceleration, so the
  gate and the abort agree.
- ``courtesy``: a second criterion of the lane-change gate, MOBIL's safe deceleration of the
  new follower under its own car-following model (:class:`CourtesyConfig`); it is comfort for
  others, not safety, and applies only where the car's model is known (background traffic).
- ``range_m = 250``: cars further away along the road are not checked. It covers the comfort
  tier's stopping distance (``v^2 / (2 comfort)``: 245 m at 35 m/s), so a stopped car is braked
  for gently; the emergency stopping distance at 40 m/s is only 100 m.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from .base import Strict


class CourtesyConfig(Strict):
    """The lane-change gate's courtesy criterion (:mod:`hgtp_sumo.safety.courtesy`): MOBIL's safe
    deceleration under the new follower's *own* car-following model, for the cars whose model the
    observation carries (SUMO-driven background traffic; listed humans, model or SUMO-driven, are
    not checked, so scenes without ``traffic:`` are unchanged).

    - ``safe_decel_mps2 = 2.0``: MOBIL's ``b_safe``; below the 3 m/s^2 that counts as hard braking
      caused (:mod:`hgtp_sumo.metrics.traffic`), with 1 m/s^2 for what the prediction misses (SUMO's step, the exact
      moment it sees the ego).
    - ``reaction_window_s = 2.0``: reaction times up to the predicted crossing of the lane line,
      at most this, are checked (a lane change takes 0.5-2 s).
    - ``horizon_s = 3.0``: the follower's model is rolled out this long after it reacts (the
      hard-braking window of :mod:`hgtp_sumo.metrics.traffic`).
    - ``lane_end_lookahead_s = 3.0``: the criterion is waived while the ego's own lane ends within
      this much travel (an on-ramp's acceleration lane; the tactical layer's
      ``lane_end_lookahead_s`` default): in dense traffic it would yield until SUMO freezes the
      ego at the dead end. The RSS gate still applies. 0 never waives.
    """

    enabled: bool = True
    safe_decel_mps2: float = Field(default=2.0, gt=0.0, le=12.0)
    reaction_window_s: float = Field(default=2.0, ge=0.0, le=5.0)
    horizon_s: float = Field(default=3.0, gt=0.0, le=10.0)
    lane_end_lookahead_s: float = Field(default=3.0, ge=0.0, le=60.0)


class SafetyConfig(Strict):
    """Parameters of the safety envelope (see the module docstring for each default's reason).

    ``enabled: false`` turns the envelope off, for studies of the raw planners. The envelope acts
    on an externally driven ego (planners, ``constant``, ``scripted``); a ``sumo`` ego is driven
    by SUMO's own collision-free car-following model and is not shielded.
    """

    enabled: bool = True
    response_time_s: float = Field(default=0.2, gt=0.0, le=2.0)
    ego_emergency_decel_mps2: float = Field(default=8.0, gt=0.0, le=12.0)
    comfort_decel_mps2: float = Field(default=2.5, gt=0.0, le=12.0)
    other_max_decel_mps2: float = Field(default=8.0, gt=0.0, le=15.0)
    other_response_time_s: float = Field(default=1.0, ge=0.0, le=3.0)
    other_accel_mps2: float = Field(default=1.5, ge=0.0, le=5.0)
    other_min_decel_mps2: float = Field(default=4.0, gt=0.0, le=12.0)
    min_gap_m: float = Field(default=1.0, ge=0.0, le=20.0)
    lateral_margin_m: float = Field(default=0.2, ge=0.0, le=2.0)
    lateral_decel_mps2: float = Field(default=4.0, gt=0.0, le=10.0)
    #: Gain [rad/m] and heading bound [rad] of the steer-back toward the lane centre when a lane
    #: change is aborted (its heading rate is bounded by ``lateral_decel_mps2 / v``).
    abort_lateral_gain_rad_per_m: float = Field(default=0.08, gt=0.0, le=1.0)
    abort_max_heading_rad: float = Field(default=0.08, gt=0.0, le=0.5)
    range_m: float = Field(default=250.0, gt=0.0, le=2000.0)
    #: The courtesy criterion of the lane-change gate (see :class:`CourtesyConfig`).
    courtesy: CourtesyConfig = CourtesyConfig()

    @model_validator(mode="after")
    def _ordered(self) -> "SafetyConfig":
        if self.comfort_decel_mps2 > self.ego_emergency_decel_mps2:
            raise ValueError("comfort_decel_mps2 must not exceed ego_emergency_decel_mps2")
        return self
