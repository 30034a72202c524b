"""RSS's lateral rule: the lateral safe distance (hand-computed and against Intel's ad-rss library)
and the envelope's lateral restriction on hand-made states (no SUMO).

Road: the real two-lane net (lane centres 0 and 3.7 m; 1.9 m between two 1.8 m wide cars on
their lane centres).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.config.safety import LateralConfig, SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety.envelope import SafetyEnvelope
from hgtp_sumo.safety.lateral import rss_lateral_safe_distance
from hgtp_sumo.types import Command, Observation, Plan, VehicleState

ROAD = load_road(Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml")
DT = 0.1
L, W = 4.5, 1.8


# ------------------------------------------------------------------------- the distance
def test_both_at_lateral_rest_hand_computed():
    # each: a rho^2/2 + (a rho)^2 / (2 b); 1 s, 0.2, 0.8: 0.1 + 0.025; 0.5 s, 0.2, 0.8: 0.025 + 0.00625
    d = rss_lateral_safe_distance(0.0, 0.0, 1.0, 0.5, 0.2, 0.8, 0.8, 0.2)
    assert d == pytest.approx(0.2 + 0.125 + 0.03125, abs=1e-12)


def test_a_car_moving_toward_the_other_hand_computed():
    # u = 1 m/s, rho = 1 s, a = 0.2, b = 0.8: 1 + 0.1 + 1.2^2 / 1.6 = 2.0; the other at rest,
    # rho 0.5 s: 0.03125; margin 0.2
    d = rss_lateral_safe_distance(1.0, 0.0, 1.0, 0.5, 0.2, 0.8, 0.8, 0.2)
    assert d == pytest.approx(0.2 + 2.0 + 0.03125, abs=1e-12)


def test_moving_apart_needs_only_the_margin():
    assert rss_lateral_safe_distance(-2.0, -1.0, 1.0, 1.0, 0.2, 0.8, 0.8, 0.3) == pytest.approx(0.3)


def test_a_car_moving_away_is_not_relied_on_to_open_the_gap_further():
    # the right car moves away at 0.5 m/s, still 0.3 m/s after its 1 s response: it counts -0.4 m
    # (its response), not the 0.05625 m more it would open while braking that motion
    toward = 2.0 * 1.0 + 0.1 + 2.2**2 / 2.0  # the left car: 2 m/s, rho 1, a 0.2, b 1
    d = rss_lateral_safe_distance(2.0, -0.5, 1.0, 1.0, 0.2, 1.0, 0.8, 0.0)
    assert d == pytest.approx(toward - 0.4, abs=1e-12)


def test_the_distance_grows_with_the_speed_toward_the_other():
    ds = [rss_lateral_safe_distance(0.0, u, 0.2, 1.0, 0.2, 4.0, 0.8, 0.2) for u in np.linspace(-1.0, 3.0, 41)]
    assert all(b >= a for a, b in zip(ds, ds[1:])) and ds[-1] > ds[0]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -1.0])
def test_wrapper_rejects_bad_input(bad):
    with pytest.raises(ValueError):
        rss_lateral_safe_distance(0.0, 0.0, bad, 1.0, 0.2, 0.8, 0.8, 0.2)
    with pytest.raises(ValueError):
        rss_lateral_safe_distance(0.0, 0.0, 1.0, 1.0, 0.2, bad if bad != -1.0 else 0.0, 0.8, 0.2)


def _adrss_lateral(u_left_right: float, u_right_left: float, rho_l: float, rho_r: float, a: float, b_l: float,
                   b_r: float, mu: float) -> float:
    """ad-rss-lib's ``calculateSafeLateralDistance`` (its C++ code through its binding); its
    lateral speeds are positive to the right, so the left car moves toward the right one at
    ``u_left_right`` and the right car toward the left one at ``u_right_left``."""
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    import ad_rss as rss
    from ad_rss import physics as P

    def obj(v_lat, rho, b):
        o = rss.rss.core.RelativeObjectState()
        o.object_type = rss.rss.world.ObjectType.OtherVehicle
        d = o.dynamics
        d.response_time = P.Duration(rho)
        d.alpha_lon.accel_max = P.Acceleration(2.0)
        d.alpha_lon.brake_max = P.Acceleration(-8.0)
        d.alpha_lon.brake_min = P.Acceleration(-4.0)
        d.alpha_lon.brake_min_correct = P.Acceleration(-3.0)
        d.max_speed_on_acceleration = P.Speed(100.0)
        d.min_longitudinal_safety_distance = P.Distance(0.0)
        d.alpha_lat.accel_max = P.Acceleration(a)
        d.alpha_lat.brake_min = P.Acceleration(-b)
        d.lateral_fluctuation_margin = P.Distance(mu)  # each car's; ad-rss adds half of each
        u = d.unstructured_settings
        u.drive_away_max_angle = P.Angle(1.0)
        u.pedestrian_turning_radius = P.Distance(2.0)
        u.vehicle_min_radius = P.Distance(3.5)
        u.vehicle_trajectory_calculation_step = P.Duration(0.2)
        u.vehicle_yaw_rate_change = P.AngularAcceleration(0.3)
        for name in dir(u):
            if name.endswith("_steps"):
                setattr(u, name, 1)
        us = o.unstructured_object_state
        us.yaw, us.yaw_rate, us.steering_angle = P.Angle(0.0), P.AngularVelocity(0.0), P.Angle(0.0)
        us.center_point = P.Distance2D()
        us.center_point.x, us.center_point.y = P.Distance(0.0), P.Distance(0.0)
        us.dimension.length, us.dimension.width = P.Distance(4.5), P.Distance(1.8)
        us.speed_range.minimum, us.speed_range.maximum = P.Speed(30.0), P.Speed(30.0)
        s = o.structured_object_state
        s.velocity.speed_lon_min, s.velocity.speed_lon_max = P.Speed(30.0), P.Speed(30.0)
        s.velocity.speed_lat_min, s.velocity.speed_lat_max = P.Speed(v_lat), P.Speed(v_lat)
        s.distance_to_enter_intersection, s.distance_to_leave_intersection = P.Distance(1000.0), P.Distance(1000.0)
        return o

    out = P.Distance(0.0)
    assert rss.rss.structured.calculateSafeLateralDistance(obj(u_left_right, rho_l, b_l), obj(-u_right_left, rho_r, b_r),
                                                           out)
    return float(str(out))


def test_distance_agrees_with_intel_ad_rss():
    rng = np.random.default_rng(17)
    n = 0
    for _ in range(60):
        u1, u2 = rng.uniform(-1.0, 3.0, 2)
        rho1, rho2 = rng.uniform(0.1, 2.0, 2)
        a = rng.uniform(0.0, 1.0)
        b1, b2 = rng.uniform(0.3, 5.0, 2)
        mu = rng.uniform(0.0, 0.5)
        ours = rss_lateral_safe_distance(u1, u2, rho1, rho2, a, b1, b2, mu)
        theirs = _adrss_lateral(u1, u2, rho1, rho2, a, b1, b2, mu)
        if ours > mu + 1e-9:  # both cars' offsets sum to more than nothing: the same formula
            n += 1
            assert ours == pytest.approx(theirs, rel=1e-4, abs=1e-4), (u1, u2, rho1, rho2, a, b1, b2, mu)
        else:
            # moving apart: RSS's definition keeps the margin mu, ad-rss-lib clamps it with the rest
            assert theirs <= ours + 1e-9
    assert n >= 30


# ---------------------------------------------------------------- the envelope's restriction
def _env(cfg: SafetyConfig | None = None) -> SafetyEnvelope:
    e = SafetyEnvelope(cfg or SafetyConfig(), ROAD, DT, L, W)
    e.warm_up()
    return e


def _car(s, d, v, psi=0.0):
    return VehicleState(s, d, psi, v, L, W)


def _cmd(ego: VehicleState, accel: float, heading: float, n: int = 5) -> Command:
    X = np.empty((n + 1, 4))
    X[0] = (ego.s_m, ego.d_m, ego.heading_rad, ego.speed_mps)
    for k in range(n):
        s, d, _, v = X[k]
        v1 = max(v + accel * DT, 0.0)
        X[k + 1] = (s + 0.5 * (v + v1) * DT * math.cos(heading), d + 0.5 * (v + v1) * DT * math.sin(heading), heading,
                    v1)
    U = np.column_stack([np.zeros(n), np.full(n, accel)])
    return Command(*map(float, X[1]), accel, 0.0, Plan("ego", 0.0, DT, X, U))


def _obs(ego: VehicleState, **others: VehicleState) -> Observation:
    return Observation(0.0, 0, DT, "ego", {"ego": ego, **others})


def _cutter(gap_m: float, u_mps: float, ego: VehicleState, v: float = 25.0, d: float = 3.3) -> VehicleState:
    """A car in the left lane ``gap_m`` ahead (bumper gap) moving right at ``u_mps``."""
    return _car(ego.s_m + L + gap_m, d, v, psi=-math.asin(u_mps / v))


def test_a_cut_in_ahead_brakes_and_bounds_the_steering_toward_it():
    ego = _car(100.0, 0.0, 32.0)
    cut = _cutter(3.0, 2.0, ego)
    # the planner steers left toward the cutter while it brakes
    cmd = _cmd(ego, -8.0, 0.05)
    dec = _env().decide(_obs(ego, cutter=cut), "ego", cmd)
    assert dec.info is not None and "hold_lateral" in dec.info.kind and "brake_emergency" in dec.info.kind
    assert dec.info.vehicle_id == "cutter"
    # at lateral rest it may not start moving toward the car: lateral velocity <= 0 over the plan
    X = dec.command.plan.states
    assert np.all(X[1:, 3] * np.sin(X[1:, 2]) <= 1e-9)
    assert dec.command.d_m <= ego.d_m + 1e-9
    assert dec.command.speed_mps == pytest.approx(32.0 - 8.0 * DT)


def test_moving_toward_it_the_ego_brakes_laterally_then_holds():
    cfg = SafetyConfig()
    ego = _car(100.0, 0.5, 32.0, psi=math.asin(1.0 / 32.0))  # 1 m/s toward the car on the left
    cut = _cutter(3.0, 2.0, ego)
    dec = _env(cfg).decide(_obs(ego, cutter=cut), "ego", _cmd(ego, -8.0, ego.heading_rad))
    X = dec.command.plan.states
    u = X[:, 3] * np.sin(X[:, 2])
    # the first step's bound: 1 m/s minus lateral braking for one step; then down to zero (the
    # lane change it was making is aborted too: its steer-back may brake harder)
    assert "hold_lateral" in dec.info.kind
    assert u[1] <= 1.0 - cfg.lateral_decel_mps2 * DT + 1e-9
    assert u[2] <= max(1.0 - 2 * cfg.lateral_decel_mps2 * DT, 0.0) + 1e-9
    assert np.all(u[3:] <= 1e-9)
    assert u[1] > 0.0  # no jump: lateral braking, not an instant stop


def test_moving_away_is_left_alone():
    ego = _car(100.0, 0.0, 32.0)
    cut = _cutter(3.0, 2.0, ego)
    cmd = _cmd(ego, -8.0, -0.03)  # away from the cutter, braking hard: nothing to add
    dec = _env().decide(_obs(ego, cutter=cut), "ego", cmd)
    assert dec.info is None or "hold_lateral" not in dec.info.kind
    assert dec.command.heading_rad == pytest.approx(-0.03)


def test_longitudinally_safe_is_not_dangerous():
    # the same lateral motion 80 m ahead: laterally unsafe but longitudinally safe -> no restriction
    ego = _car(100.0, 0.0, 32.0)
    cut = _cutter(80.0, 2.0, ego, v=32.0)
    cmd = _cmd(ego, 0.0, 0.02)
    dec = _env().decide(_obs(ego, cutter=cut), "ego", cmd)
    assert dec.info is None and dec.command is cmd


def test_a_lane_keeping_car_alongside_is_not_dangerous():
    # alongside in the next lane, drifting 0.3 m/s toward the ego: laterally safe, no restriction
    ego = _car(100.0, 0.0, 32.0)
    other = _car(101.0, 3.7, 32.0, psi=-math.asin(0.3 / 32.0))
    cmd = _cmd(ego, 0.0, 0.01)
    dec = _env().decide(_obs(ego, other=other), "ego", cmd)
    assert dec.info is None and dec.command is cmd


def test_the_rule_can_be_turned_off():
    ego = _car(100.0, 0.0, 32.0)
    cut = _cutter(3.0, 2.0, ego)
    cfg = SafetyConfig(lateral=LateralConfig(enabled=False))
    dec = _env(cfg).decide(_obs(ego, cutter=cut), "ego", _cmd(ego, -8.0, 0.05))
    assert dec.info is None or "hold_lateral" not in dec.info.kind
