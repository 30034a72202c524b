"""Courtesy to the new follower: MOBIL's safe-deceleration criterion, under the follower's own model.

MOBIL (Kesting, Treiber and Helbing 2007, "General lane-changing model MOBIL for car-following
models", Eq. 2) lets a car change lanes only if the car that becomes its follower in the target
lane need not brake harder than ``b_safe``::

    a_new_follower(after the change) >= -b_safe

with the acceleration given by *that follower's* car-following model. The envelope's RSS gate
(:mod:`hgtp_sumo.safety.envelope`) asks a different question -- can the follower avoid a
collision if it brakes at least ``other_min_decel_mps2`` after a reaction time -- which passes
cut-ins that make a SUMO IDM follower brake at its emergency deceleration (in the traffic sweeps: the
follower 4-14 m behind at a similar speed, 6-9 m/s^2). This module is the second criterion of the
gate, for cars whose model is known (:class:`~hgtp_sumo.types.CarFollowing`, SUMO-driven
background traffic).

Notation: the new follower at speed ``v_f`` with bumper gap ``g`` to the ego at speed ``v_e``;
its vType's ``a`` (accel), ``b`` (decel), ``b_e`` (emergency decel), ``T`` (tau), ``s0`` (minGap),
``v0`` (desired speed), ``delta``. Accelerations of the models (SUMO's definitions):

- IDM (and EIDM, approximated by the IDM it extends)::

      s* = s0 + max(0, v_f T + v_f (v_f - v_e) / (2 sqrt(a b)))
      acc = a (1 - (v_f / v0)^delta - (s* / g)^2)

- Krauss: SUMO's own safe speed (``MSCFModel::maximumSafeFollowSpeed``, Euler update, as SUMO 1.28
  computes it; :func:`_krauss_safe_speed`): the speed from which the follower, after its reaction
  time ``T`` and braking at ``b`` in steps of ``dt``, stops within ``g - s0`` plus the ego's own
  braking distance at ``max(b, b_lead)``, where ``b_lead`` is the deceleration SUMO's cars assume
  of the ego (its vType's ``apparentDecel``: :data:`SUMO_PASSENGER_DECEL_MPS2` for the cars this
  project drives, the user's vType in ``attach``); a safe speed below ``v_f - b dt`` is SUMO's
  emergency braking, at 1.2 times the deceleration that just avoids a collision (at least ``b``).
  ``acc = (min(v_s, v_f + a dt, max(v0, v_f - b dt)) - v_f) / dt``.

Both are bounded below by ``-b_e`` (SUMO's emergency deceleration).

*When the follower reacts*: SUMO's followers see an externally moved car only once its centre is
in their lane (docs/sumo.md, 'Perception of an externally moved car'), so the follower keeps
its speed until the ego's centre crosses
the line, predicted from the command's lateral speed (``t_x``, at most ``reaction_window_s``;
the whole window when the ego is not moving toward the lane). The ego keeps the commanded
acceleration for ``rho`` and then its speed; the envelope passes the commanded braking but not
an acceleration (a car ahead may cap it: counting on it passed cut-ins that then braked a car). Since the crossing may come earlier or later than
predicted, the criterion is required for every reaction time ``t_r`` in ``0, dt_r, ..., t_x``
(``dt_r = 0.25 s``), each followed by ``horizon_s`` of the follower's model in closed loop
(Euler, 0.1 s; the ego brakes at its commanded deceleration until ``rho`` -- also inside the
rollout when ``t_r < rho`` -- and keeps its speed after): the least acceleration over all of them must be
``>= -b_safe``, and the gap must stay positive.

Kernels are ``@njit`` scalar functions without allocation; the car-following row layout is
:data:`CF_FIELDS` (``cf_row``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..config.traffic import SUMO_PASSENGER_DECEL_MPS2
from ..types import CarFollowing

#: Row layout of a car-following model for the kernels, shape (8,).
CF_FIELDS: tuple[str, ...] = ("model", "accel", "decel", "emergency_decel", "tau", "min_gap", "desired_speed", "delta")
(_CF_MODEL, _CF_A, _CF_B, _CF_BE, _CF_TAU, _CF_S0, _CF_V0, _CF_DELTA) = range(8)
N_CF = 8
#: Model codes: 0 unknown (no courtesy check), 1 IDM (also EIDM), 2 Krauss.
CF_UNKNOWN, CF_IDM, CF_KRAUSS = 0.0, 1.0, 2.0
_MODEL_CODES = {"IDM": CF_IDM, "EIDM": CF_IDM, "Krauss": CF_KRAUSS}
_DT = 0.1       # the rollout's step [s] (SUMO's step in every scenario)
_NUMERICAL_EPS = 0.001        # SUMO's NUMERICAL_EPS (StdDefs.h)
_EMERGENCY_AMPLIFIER = 1.2    # SUMO's EMERGENCY_DECEL_AMPLIFIER (MSCFModel.h)
_DT_REACT = 0.25  # spacing of the reaction times checked [s]


def cf_row(cf: CarFollowing | None, out: np.ndarray) -> None:
    """Fill ``out`` (N_CF,) with the kernel row of ``cf`` (model code 0 when None or another model)."""
    if cf is None:
        out[:] = 0.0
        return
    out[_CF_MODEL] = _MODEL_CODES.get(cf.model, CF_UNKNOWN)
    out[_CF_A] = cf.accel_mps2
    out[_CF_B] = cf.decel_mps2
    out[_CF_BE] = cf.emergency_decel_mps2
    out[_CF_TAU] = cf.tau_s
    out[_CF_S0] = cf.min_gap_m
    out[_CF_V0] = cf.desired_speed_mps
    out[_CF_DELTA] = cf.delta


@njit(cache=True, nogil=True)
def _brake_gap_euler(v, b):
    """Distance [m] SUMO's Euler update covers braking from ``v`` at ``b`` in steps of ``_DT``
    (``MSCFModel::brakeGapEuler`` without headway)."""
    dv = b * _DT
    n = int(v / dv)
    return _DT * (n * v - dv * n * (n + 1) / 2.0)


@njit(cache=True, nogil=True)
def _safe_stop_speed_euler(gap, b, tau):
    """The largest speed [m/s] from which braking at ``b`` in steps of ``_DT`` after ``tau`` stops
    within ``gap`` (``MSCFModel::maximumSafeStopSpeedEuler``)."""
    g = gap - _NUMERICAL_EPS
    if g < 0.0:
        return 0.0
    bb = b * _DT
    n = math.floor(0.5 - ((tau + (math.sqrt(_DT * _DT + 4.0 * (_DT * (2.0 * g / bb - tau) + tau * tau)) * -0.5)) / _DT))
    h = 0.5 * n * (n - 1.0) * bb * _DT + n * bb * tau
    r = (g - h) / (n * _DT + tau)
    return n * bb + r


@njit(cache=True, nogil=True)
def _krauss_safe_speed(gap, v, v_lead, b_lead, b, b_e, tau):
    """SUMO's ``MSCFModel::maximumSafeFollowSpeed`` (Euler update) [m/s]: ``gap`` is the bumper gap
    less the follower's minGap [m]; ``b_lead`` the leader's apparent deceleration (module docstring)."""
    if gap >= 0.0:
        x = _safe_stop_speed_euler(gap + _brake_gap_euler(v_lead, max(b, b_lead)), b, tau)
    else:
        x = max(v - b_e * _DT, 0.0)
    if b != b_e and (v - x) / _DT > b + _NUMERICAL_EPS:
        # SUMO's emergency deceleration (MSCFModel::calculateEmergencyDeceleration), amplified
        if gap <= 0.0:
            need = b_e
        else:
            b1 = 0.5 * v * v / (gap + 0.5 * v_lead * v_lead / b_lead)
            need = b1 if b1 <= b_lead else 0.5 * (v * v - v_lead * v_lead) / gap
        safe = min(max(_EMERGENCY_AMPLIFIER * need, b), (v - x) / _DT)
        x = max(v - safe * _DT, 0.0)
    return x


@njit(cache=True, nogil=True)
def _cf_accel(row, v, gap, v_lead, b_lead):
    """Acceleration [m/s^2] of a car at speed ``v`` behind a leader at ``v_lead`` with bumper gap
    ``gap`` under the model of ``row`` (module docstring), bounded below by its emergency decel;
    ``b_lead`` [m/s^2] is the leader's deceleration as the car assumes it (Krauss only)."""
    a = row[_CF_A]
    b = row[_CF_B]
    v0 = max(row[_CF_V0], 0.1)
    if row[_CF_MODEL] == CF_KRAUSS:
        vs = _krauss_safe_speed(gap - row[_CF_S0], v, v_lead, b_lead, b, row[_CF_BE], row[_CF_TAU])
        vn = min(vs, v + a * _DT, max(v0, v - b * _DT))
        acc = (max(vn, 0.0) - v) / _DT
    else:
        s_star = row[_CF_S0] + max(0.0, v * row[_CF_TAU] + v * (v - v_lead) / (2.0 * math.sqrt(a * b)))
        g = max(gap, 1e-3)
        acc = a * (1.0 - (v / v0) ** row[_CF_DELTA] - (s_star / g) ** 2)
    return max(acc, -row[_CF_BE])


@njit(cache=True, nogil=True)
def _ego_advance(v, a, t):
    """Distance [m] the ego covers in ``t`` [s] from speed ``v`` at acceleration ``a`` (speed floored at 0)."""
    if t <= 0.0:
        return 0.0
    if a < 0.0 and v + a * t < 0.0:
        return 0.5 * v * v / (-a)
    return v * t + 0.5 * a * t * t


@njit(cache=True, nogil=True)
def _least_accel(gap0, v_e, a_e, rho, v_f, row, t_x, horizon_s, b_lead):
    """The least acceleration the follower's model asks for over every reaction time in
    ``[0, t_x]`` and the ``horizon_s`` after it (module docstring); ``-inf`` if the gap closes."""
    worst = math.inf
    n_r = int(t_x / _DT_REACT + 1e-9) + 1
    n_h = int(horizon_s / _DT + 0.5)
    for i in range(n_r):
        tr = i * _DT_REACT
        t1 = min(tr, rho)
        ve = max(v_e + a_e * t1, 0.0)
        xe = _ego_advance(v_e, a_e, t1) + ve * (tr - t1)
        g = gap0 + xe - v_f * tr
        vf = v_f
        t = tr
        for _ in range(n_h):
            if g <= 0.0:
                return -math.inf
            acc = _cf_accel(row, vf, g, ve, b_lead)
            if acc < worst:
                worst = acc
            vn = max(vf + acc * _DT, 0.0)
            # the ego keeps braking until its response time ``rho`` (also when ``t_r < rho``)
            b = min(max(rho - t, 0.0), _DT)
            ve_b = max(ve + a_e * b, 0.0)
            dx_e = _ego_advance(ve, a_e, b) + ve_b * (_DT - b)
            g += dx_e - 0.5 * (vf + vn) * _DT
            vf = vn
            ve = ve_b
            t += _DT
    return worst


@njit(cache=True, nogil=True)
def _crossing_time(d0, d1, dt, d_other, lo, hi, window):
    """Seconds until the ego's centre (at ``d0``, commanded to ``d1`` after ``dt``) crosses into the
    lane of a car at ``d_other``, the band ``[lo, hi]`` [m] of that lane by the lane rule
    (:func:`~hgtp_sumo.road.lanes.lane_rule`), at most ``window``; 0 if already in."""
    if d_other > d0:
        dist = lo - d0
        v_lat = (d1 - d0) / dt
    else:
        dist = d0 - hi
        v_lat = (d0 - d1) / dt
    if dist <= 0.0:
        return 0.0
    if v_lat <= 1e-6:
        return window
    return min(dist / v_lat, window)


def least_follower_accel(gap_m: float, ego_speed_mps: float, ego_accel_mps2: float, response_time_s: float,
                         follower_speed_mps: float, follower: CarFollowing, crossing_s: float,
                         horizon_s: float = 3.0, ego_apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2) -> float:
    """The least acceleration [m/s^2] ``follower`` (its own model) needs behind the ego over every
    reaction time in ``[0, crossing_s]`` and ``horizon_s`` after it (module docstring); ``-inf``
    when the gap closes. ``ego_apparent_decel_mps2``: the ego's deceleration as SUMO's cars assume
    it. Raises ``ValueError`` for a model the kernels do not know."""
    if follower.model not in _MODEL_CODES:
        raise ValueError(f"follower.model: expected one of {sorted(_MODEL_CODES)}, got {follower.model!r}")
    vals = (gap_m, ego_speed_mps, ego_accel_mps2, response_time_s, follower_speed_mps, crossing_s, horizon_s,
            ego_apparent_decel_mps2)
    if not all(math.isfinite(x) for x in vals) or crossing_s < 0 or horizon_s <= 0 or ego_apparent_decel_mps2 <= 0:
        raise ValueError("least_follower_accel: finite arguments with crossing_s >= 0, horizon_s > 0, "
                         f"ego_apparent_decel_mps2 > 0, got {vals}")
    row = np.empty(N_CF)
    cf_row(follower, row)
    return float(_least_accel(float(gap_m), float(ego_speed_mps), float(ego_accel_mps2), float(response_time_s),
                              float(follower_speed_mps), row, float(crossing_s), float(horizon_s),
                              float(ego_apparent_decel_mps2)))
