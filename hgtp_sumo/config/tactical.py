"""Settings of the tactical planner (Fisac et al. 2019, Sec. III-C), with presets.

Every number of the tactical problem is a field here, SI units, road frame (``d`` from the centre
of the right lane, + left). Lane centres, lane widths and road edges are *not* settings: they come
from the :class:`~hgtp_sumo.road.Road` the planner is built for; shape parameters that the
authors tied to the lane width are given as fractions of it (``*_lane_widths``).

Per car (``leader`` = the AV, ``follower`` = the AV's model of the human, also the reward of the
``optimizer`` human), the reward of a plan is the sum over the horizon steps (no ``dt`` factor,
as in the authors' code) of named terms (:mod:`hgtp_sumo.tactical.terms` has the formulas)::

    R = sum_{k=1..M} [ lane + edge + speed + other_car + behind ](x_k)
      + sum_{k=0..M-1} control(u_k)
      + terminal_scale * V(g(x_M))          (only when a strategic table is given)

Preset ``paper``: the authors' magnitudes (``personalDriving`` tactical rewards and the weights the
task lists: lane 1 with the left lane weighted 4 vs 1 on the right, edges -50, speed -10, other car
-60, behind -3, control -0.1, strategic scale 5), converted from their "vis units"
(28.46 m per unit) to SI by :func:`_authors_to_si`. The conversion matters only where a weight
multiplies a dimensional quantity: the speed term ``-10 (v - v_goal)^2`` in (unit/s)^2 becomes
``-10 / 28.46^2 = -0.01235`` per (m/s)^2 -- taken literally in SI it would outweigh a collision
(-60) for a 2.5 m/s speed error. Preset ``paper_long``: the same with M = 20 and the three
full-left / straight / full-right initialisations (the paper's strong tactical baseline).
"""

from __future__ import annotations

from typing import Any, Literal, Mapping

from pydantic import Field, field_validator, model_validator

from .base import PresetConfig, Seq, Strict

#: Names of the plan initialisations (see ``hgtp_sumo.tactical.inits``); the last six are the
#: authors' ``INIT_PLAN_SCHEME`` options (``lsr`` and ``maintain_speed_lsr`` stand for three plans).
InitName = Literal["shifted", "straight", "left", "right", "keep_speed", "keep_speed_left", "keep_speed_right",
                   "prev_opt", "previous", "maintain_speed_prev_steer", "max_speed_prev_steer",
                   "lsr", "maintain_speed_lsr"]


def _authors_to_si() -> dict[str, float]:
    """The authors' tactical shape constants, converted from vis units (0.13 units = 3.7 m)."""
    m_per_u = 3.7 / 0.13
    return dict(
        speed_per_mps2=-10.0 / m_per_u**2,
        other_sigma_long_m=0.14 * m_per_u,  # Trajectory.r_gaussian length .14
        other_sigma_lat_m=0.03 * m_per_u,  # width .03
        behind_slope_per_m=100.0 / m_per_u,  # BEHIND_REWARD_SLOPE = 1 / 0.01 per unit
        drag_per_m=0.016745192307692 / m_per_u,  # FRICTION per unit -> per metre
    )


#: Bumped whenever a change to the planners' code (tactical, policies, inference) changes what a
#: run with the same settings does; it is part of every scenario's hash, so ``batch --resume``
#: and the run folders never mix runs of different planner code. 1: presets resolved at load,
#: the adaptive planner. 2: the scene: a partner chosen by a rule with
#: hysteresis, the K nearest other cars in both cars' rewards, model humans that avoid them.
PLANNER_VERSION = 2


#: The AV's ``route_lookahead_s`` [s] (:class:`CarRewardConfig`): LC2013's strategic look-ahead.
LEADER_ROUTE_LOOKAHEAD_S = 10.0


class VehicleModelConfig(Strict):
    """The bicycle model of both cars in the planner (see :mod:`hgtp_sumo.dynamics`)."""

    kind: Literal["kinematic", "dynamic"] = "kinematic"
    wheelbase_m: float = Field(default=3.0, gt=0.0, le=20.0)
    drag_per_m: float = Field(default=5.8835e-4, ge=0.0, lt=1.0)
    steer_max_rad: float = Field(default=0.0867, gt=0.0, le=1.0)
    accel_min_mps2: float = Field(default=-5.0, lt=0.0, ge=-15.0)
    accel_max_mps2: float = Field(default=2.5, gt=0.0, le=10.0)
    substeps: int = Field(default=1, ge=1, le=100)
    mass_kg: float = Field(default=1500.0, gt=0.0)
    yaw_inertia_kgm2: float = Field(default=2500.0, gt=0.0)
    front_axle_m: float = Field(default=1.4, gt=0.0)
    cornering_front_n_per_rad: float = Field(default=80000.0, gt=0.0)
    cornering_rear_n_per_rad: float = Field(default=80000.0, gt=0.0)
    min_tyre_speed_mps: float = Field(default=5.0, gt=0.0)

    @model_validator(mode="after")
    def _axle(self) -> "VehicleModelConfig":
        if not self.front_axle_m < self.wheelbase_m:
            raise ValueError("front_axle_m must be smaller than wheelbase_m")
        return self


class ControlBoundsConfig(Strict):
    """Box bounds of one car's controls in the planner's game: steering ``+-steer_max_rad``,
    acceleration ``accel_min_mps2 .. accel_max_mps2`` (see ``TacticalConfig.follower_bounds``)."""

    steer_max_rad: float = Field(gt=0.0, le=1.0)
    accel_min_mps2: float = Field(lt=0.0, ge=-15.0)
    accel_max_mps2: float = Field(gt=0.0, le=10.0)


class CarRewardConfig(Strict):
    """Weights and shapes of one car's tactical reward terms (formulas in ``tactical.terms``)."""

    lane: float = 1.0
    #: Per-lane gains, lane 0 (right) first; must have one entry per lane of the road.
    lane_gains: Seq[float] = (1.0, 4.0)
    lane_sigma_lane_widths: float = Field(default=0.25, gt=0.0, le=5.0)
    edge: float = -50.0
    #: The edge sigmoid equals ``edge_ref_cost`` at ``edge_ref_lane_widths`` inside the edge.
    edge_ref_cost: float = Field(default=0.1, gt=0.0, lt=0.5)
    edge_ref_lane_widths: float = Field(default=0.3, gt=0.0, le=5.0)
    speed_per_mps2: float = -0.012345
    goal_speed_mps: float = Field(default=35.0, ge=0.0, le=70.0)
    other_car: float = -60.0
    other_sigma_long_m: float = Field(default=3.9846, gt=0.0)
    other_sigma_lat_m: float = Field(default=0.8538, gt=0.0)
    behind: float = 0.0
    behind_slope_per_m: float = Field(default=3.5135, gt=0.0)
    behind_halfwidth_lane_widths: float = Field(default=0.5, gt=0.0, le=5.0)
    control: float = -0.1
    control_ref_steer_rad: float = Field(default=0.0867, gt=0.0)
    control_ref_accel_mps2: float = Field(default=2.5, gt=0.0)
    #: The control term counts the acceleration beyond the one that holds the car's speed at the
    #: replan's start against the model's drag (``drag_per_m * v0^2``). Off (the paper's cars),
    #: the 0.5 s horizon settles 1-2 m/s below the goal speed: holding the speed costs effort at
    #: every step, while the speed it keeps pays mostly beyond the horizon; on, a car taken over
    #: drives at its desired speed as SUMO's driver does. Off by default (the paper's cars); a
    #: vehicle taken over from the user's simulation sets it (``config.road_fit``).
    control_holds_speed: bool = False
    #: Multiplies the strategic value of the predicted final state (0: no terminal term).
    terminal_scale: float = Field(default=5.0, ge=0.0)
    #: On roads whose lanes change along s: a lane that is gone this much travel time ahead (a
    #: lane that ends) has lane gain 0 and, when it is an outer lane, is not offered at all (its
    #: road edge moves inward, so even a car in it is pushed out before the dead end;
    #: ``tactical.terms.lanes_for_car``); unused on straight roads.
    lane_end_lookahead_s: float = Field(default=3.0, ge=0.0, le=60.0)
    #: On such roads: a lane the car is *not* in that ends within this much travel time ahead is
    #: not offered at all (it lies outside the road edges the car's edge term sees): the car would
    #: have to leave it again before its end (a lane change in and one out, ~2-3 s each), and SUMO
    #: stops a car at a dead end. Longer keeps a merging car out of the acceleration lane it could
    #: still use to pass (8 s: the on-ramp sweep fell from 19 to 8 of 20 merges ahead); 4 s let the
    #: car back in too late (a dead end in the sweep). 0 turns this off.
    lane_entry_lookahead_s: float = Field(default=5.0, ge=0.0, le=60.0)
    #: On route roads: a lane that leads off the car's route (an exit's lane on a through route,
    #: the motorway's lanes on an exit route, a lane running into one its vClass may not use;
    #: ``Road.route_leaving``) and needs ``n`` lane changes to one that continues is treated like a
    #: lane that ends -- gain 0, not offered when outer -- from ``n`` times this much travel time
    #: before it leads away: SUMO's LC2013 looks 10 s ahead per change for its strategic lane
    #: changes, so the car gets over while it has room to find a gap (3 s, the lane-end look-ahead,
    #: left it in an exit lane until the gap it needed had closed). Dead ends (acceleration
    #: lanes, dropped lanes) keep the rules above. 0 turns this off (the AV's model of a human:
    #: it does not know the human's route).
    route_lookahead_s: float = Field(default=0.0, ge=0.0, le=60.0)


class SolverConfig(Strict):
    """How the tactical game is solved and how much time it may take."""

    #: ``ibr``: alternate best responses; ``nested``: the human's best response is re-solved
    #: inside every evaluation of the AV's objective (the authors' form).
    method: Literal["ibr", "nested"] = "ibr"
    #: Best-response optimiser: the projected L-BFGS compiled in numba, or scipy's L-BFGS-B.
    backend: Literal["numba", "scipy"] = "numba"
    #: L-BFGS memory (numba backend).
    memory: int = Field(default=8, ge=1, le=50)
    ibr_rounds: int = Field(default=3, ge=1, le=50)
    #: IBR has converged when no control of either plan moved by more than this (max abs).
    ibr_tol: float = Field(default=1e-3, gt=0.0)
    max_iter: int = Field(default=30, ge=1, le=10_000)
    #: Stop a best response when the relative decrease of the objective is below this ...
    ftol: float = Field(default=1e-8, gt=0.0)
    #: ... or the projected gradient (numba: in controls scaled by their bounds) below this.
    gtol: float = Field(default=1e-5, gt=0.0)
    inner_max_iter: int = Field(default=20, ge=1, le=10_000)
    #: Initialisations of the AV's plan, each solved, the best objective kept (``lsr`` and
    #: ``maintain_speed_lsr`` expand to three plans each).
    inits: Seq[InitName] = ("shifted",)
    #: Which initialisation's solution is executed: ``best`` (highest AV reward) or ``last`` (the
    #: authors' code: their ``NestedMaximizer.maximize`` returns the optimum of the last
    #: initialisation it tried, while the prediction of the human is her response to the best).
    keep: Literal["best", "last"] = "best"
    #: Initialisation of the predicted human plan. A scheme of several plans (``lsr``,
    #: ``maintain_speed_lsr``) solves the game once per (AV initialisation, human initialisation)
    #: pair, AV initialisation outer, and keeps the best (or, ``keep: last``, the last) of all --
    #: the authors' ``NestedMaximizer`` (``num_optimizations_r x num_optimizations_h``).
    follower_init: InitName = "shifted"
    #: Initialisations of the ``optimizer`` human's own best response (``TacticalPlanner.respond``),
    #: each solved, the best kept (the authors' ``SimpleOptimizerCar``: ``previous``).
    respond_inits: Seq[InitName] = ("shifted",)
    #: Add the influence term (gradient through the human's best response, Sadigh 2016).
    influence: bool = False
    #: Step of the central differences of analytic gradients that form the human's Hessians.
    influence_fd_step: float = Field(default=1e-6, gt=0.0, le=1e-2)
    #: Wall-time budget of one replan; overrun -> the safe fallback.
    deadline_s: float = Field(default=0.1, gt=0.0, le=60.0)

    @field_validator("inits", "respond_inits")
    @classmethod
    def _inits(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        if not 1 <= len(v) <= 8:
            raise ValueError("expected 1 to 8 initialisation names")
        if len(set(v)) != len(v):
            raise ValueError("names must be distinct")
        return v


class FallbackConfig(Strict):
    """The safe fallback plan: keep the nearest lane (heading toward its centre, then along it)
    and brake at a comfortable ``decel_mps2`` down to ``min_speed_mps``.

    Heading command ``psi* = -clip(lateral_gain_rad_per_m (d - c), +-max_heading_rad)``, steering
    ``delta = atan(L heading_gain_per_s (psi* - psi) / v)`` clipped to the steering bound.
    """

    decel_mps2: float = Field(default=2.0, gt=0.0, le=8.0)
    lateral_gain_rad_per_m: float = Field(default=0.05, ge=0.0, le=1.0)
    max_heading_rad: float = Field(default=0.05, ge=0.0, le=0.5)
    heading_gain_per_s: float = Field(default=1.5, ge=0.0, le=20.0)
    min_speed_mps: float = Field(default=0.0, ge=0.0, le=70.0)


class IdmPredictionConfig(Strict):
    """The IDM car-following prediction of the scene's other cars (``others.prediction: idm``,
    :mod:`hgtp_sumo.scene.predict`): each car keeps its lane and follows the nearest predicted
    car ahead in it (the ego and the partner at constant velocity), Treiber's IDM::

        a = a_max [1 - (v / v0)^delta - (s* / gap)^2],  s* = s0 + v T + v (v - v_lead) / (2 sqrt(a_max b))

    Defaults: SUMO's IDM vType defaults (accel 2.6, decel 4.5, tau 1 s, minGap 2.5 m, delta 4).
    ``desired_speed_mps`` None: each car's current speed (on a free road it keeps its speed)."""

    accel_mps2: float = Field(default=2.6, gt=0.0, le=10.0)
    decel_mps2: float = Field(default=4.5, gt=0.0, le=15.0)
    time_headway_s: float = Field(default=1.0, gt=0.0, le=5.0)
    min_gap_m: float = Field(default=2.5, ge=0.0, le=20.0)
    delta: float = Field(default=4.0, gt=0.0, le=10.0)
    desired_speed_mps: float | None = Field(default=None, gt=0.0, le=70.0)
    #: The hardest braking the prediction allows [m/s^2] (IDM alone is unbounded near a collision).
    max_decel_mps2: float = Field(default=9.0, gt=0.0, le=20.0)


class OthersConfig(Strict):
    """The scene's other cars in the tactical problem (:mod:`hgtp_sumo.scene`): besides the partner
    (the car the game is played with), the ``max_cars`` nearest other vehicles within ``range_m``
    (road-frame distance from the planning car's centre) enter both cars' rewards through the
    ``other_car`` and ``behind`` terms, each moving along a fixed prediction: ``constant_velocity``
    (its current speed and heading) or ``idm`` (keeps its lane, IDM car-following, ``idm``).
    ``max_cars: 0`` is the paper's two-car problem."""

    max_cars: int = Field(default=8, ge=0, le=32)
    range_m: float = Field(default=150.0, gt=0.0, le=1000.0)
    prediction: Literal["constant_velocity", "idm"] = "constant_velocity"
    idm: IdmPredictionConfig = IdmPredictionConfig()
    #: The others' ``behind`` term fades with the distance behind the car (``tactical.terms``): it
    #: has half its weight ``behind_range_m`` behind it (30 m: about a second of headway at highway
    #: speed), with slope ``behind_fade_per_m`` (0.2/m: 88 % at 20 m, 12 % at 40 m). The partner's
    #: ``behind`` term is the paper's (it does not fade).
    behind_range_m: float = Field(default=30.0, gt=0.0, le=500.0)
    behind_fade_per_m: float = Field(default=0.2, gt=0.0, le=10.0)


class TacticalConfig(PresetConfig):
    """Everything the tactical planner uses (see the module docstring)."""

    horizon_steps: int = Field(default=5, ge=1, le=200)
    dt_s: float = Field(default=0.1, gt=0.0, le=1.0)
    vehicle: VehicleModelConfig = VehicleModelConfig()
    leader: CarRewardConfig = CarRewardConfig(behind=-3.0, goal_speed_mps=35.0, route_lookahead_s=LEADER_ROUTE_LOOKAHEAD_S)
    follower: CarRewardConfig = CarRewardConfig(behind=0.0, goal_speed_mps=32.0)
    solver: SolverConfig = SolverConfig()
    fallback: FallbackConfig = FallbackConfig()
    #: Control bounds of the follower (the AV's model of the human) in the game, when they differ
    #: from the vehicle's (``None``: the ``vehicle`` bounds for both cars). The authors' nested
    #: solve bounds its human model by ``HIERARCHICAL_HUMAN_CONTROL_BOUNDS`` (steering +-0.104 rad,
    #: acceleration +-2.5 m/s^2), not by the cars' own bounds. Also the bounds of the
    #: ``optimizer`` human's own best response (``TacticalPlanner.respond``), who is the follower
    #: of her planner.
    follower_bounds: ControlBoundsConfig | None = None
    others: OthersConfig = OthersConfig()

    @classmethod
    def presets(cls) -> Mapping[str, Any]:
        return PRESETS


def _paper() -> dict[str, Any]:
    a = _authors_to_si()
    car = dict(
        lane=1.0, lane_gains=[1.0, 4.0], lane_sigma_lane_widths=0.25,
        edge=-50.0, edge_ref_cost=0.1, edge_ref_lane_widths=0.3,
        speed_per_mps2=a["speed_per_mps2"],
        other_car=-60.0, other_sigma_long_m=a["other_sigma_long_m"], other_sigma_lat_m=a["other_sigma_lat_m"],
        behind_slope_per_m=a["behind_slope_per_m"], behind_halfwidth_lane_widths=0.5,
        control=-0.1, control_ref_steer_rad=0.0867, control_ref_accel_mps2=2.5, control_holds_speed=False,
        terminal_scale=5.0,
    )
    return dict(
        horizon_steps=5, dt_s=0.1,
        vehicle=VehicleModelConfig(drag_per_m=a["drag_per_m"]).model_dump(),
        leader=dict(car, behind=-3.0, goal_speed_mps=35.0, route_lookahead_s=LEADER_ROUTE_LOOKAHEAD_S),
        follower=dict(car, behind=0.0, goal_speed_mps=32.0),
        solver=SolverConfig().model_dump(),
        fallback=FallbackConfig().model_dump(),
        follower_bounds=None,
        others=OthersConfig().model_dump(),
    )


def _paper_long() -> dict[str, Any]:
    d = _paper()
    d["horizon_steps"] = 20
    d["solver"] = dict(d["solver"], inits=["left", "straight", "right"], deadline_s=0.5)
    return d


PRESETS = {"paper": _paper, "paper_long": _paper_long}
