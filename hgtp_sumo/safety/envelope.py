"""The safety envelope: situation -> check -> proper response, independent of any human model.

Every step, before a command reaches SUMO, the ego's command is checked against every car within
``range_m`` under *non-cooperative* predictions (never the planner's prediction of them), in the
three steps of Intel's ad-rss-lib (docs/design.md, 'Safety envelope'):

1. **Situation** (:meth:`SafetyEnvelope.decide`): for each other car, its bumper gap to the ego
   along ``s`` and whether the two *share a lane* -- now (the ego's body at ``x0``) and after the
   command (its widened extent at ``x1``); a car shared after but not now is *newly* shared. Lateral extents come from the oriented footprints (``h_d = (L|sin psi| + W|cos psi|)/2``);
   the ego's extent is widened toward where it moves by its lateral stopping distance
   ``v_lat rho + v_lat^2 / (2 b_lat)``, the other's by ``|v_lat| rho`` toward where it moves, and
   they share a lane when those extents come closer than ``lateral_margin_m``.
2. **Check** (kernel ``_assess``): with the exact minimum gap of :mod:`hgtp_sumo.safety.rss`,

   - a car *ahead* in a shared lane: the ego keeps the candidate acceleration ``a`` for
     ``response_time_s`` and then brakes at ``ego_emergency_decel_mps2``, the car brakes at up to
     ``other_max_decel_mps2`` from now (RSS's rear-car rule): safe iff the gap stays >= ``min_gap_m``.
     This bounds ``a`` from above: ``a_hi`` is the largest safe acceleration (bisection, the min gap
     is monotone in ``a``). A *comfort tier* comes first, for accelerations above ``-comfort``:
     the ego braking at ``comfort_decel_mps2`` after its response stops behind the car *if the car
     keeps its speed*. It never binds behind cars at the ego's speed, but makes the ego brake
     gently and early for slow or stopped cars, before the RSS tier needs emergency braking;
   - the *end of the ego's lane* (an acceleration lane; :mod:`hgtp_sumo.safety.lane_end`): the lane
     holding the ego's centre after the command ends like a stopped car across it, under RSS's
     rule: keeping ``a`` for ``response_time_s`` and braking at ``ego_emergency_decel_mps2``, the
     ego stops ``MERGE_ROOM_M`` short of the end (room to merge from standing), or ``min_gap_m``
     short while it merges out of the lane (the gate passed the change). It bounds ``a`` like a
     car ahead; while it binds the response steers back to the centre of
     that lane (the ego stops in its lane, not across the line where cars pass), and a merge it
     brakes re-checks the cars it enters in front of at that braking (aborted if one fails). Roads
     whose lanes all run to the route's end never compute it;
   - a car *behind* that the command makes the ego share a lane with (a lane change in front of
     it): the car keeps accelerating at ``other_accel_mps2`` for ``other_response_time_s`` and then
     brakes at ``other_min_decel_mps2``, the ego brakes at ``comfort_decel_mps2`` after its
     response: safe iff the gap stays >= ``min_gap_m``. A car behind in the lane the ego already
     holds is that car's responsibility (RSS) and is not checked;
   - *RSS's lateral rule* (``lateral``, :mod:`hgtp_sumo.safety.lateral`): a car whose footprint
     is laterally closer to the ego's than RSS's lateral safe distance (each car's lateral velocity
     toward the other kept for its lateral response time, then braked) is checked as a car ahead
     above although it shares no lane yet (a cut-in is braked for when it starts); when its
     longitudinal distance is unsafe too (side by side, or the rear-car rule failing at the
     ego's speed: RSS's dangerous situation) the ego's lateral velocity toward it after the step
     is bounded by ``max(u0 - lateral_decel dt, 0)``. Footprints that already overlap laterally
     are the longitudinal rule's when the car is behind or its centre within the fluctuation
     margin of the ego's;
   - *courtesy* (``courtesy``, :mod:`hgtp_sumo.safety.courtesy`), for a car behind in the lane the
     ego moves toward, from when its widened extent reaches the lane until its *centre* is in it
     (SUMO's followers see it from then on; the body may already overlap the lane), when the car's
     own car-following model is known (``VehicleState.car_following``: SUMO-driven background
     traffic): MOBIL's safe-deceleration criterion -- under that model the car must not need to
     brake harder than ``courtesy.safe_decel_mps2`` once the ego is in its lane. Lanes by the
     project's lane rule (:func:`~hgtp_sumo.road.lanes.lane_rule`, :meth:`Road.lanes_near`): the
     follower's lane at its own ``s``, the ego's at its own. Waived while the ego's own lane ends
     within ``courtesy.lane_end_lookahead_s`` (an acceleration lane: yielding there ends at the
     dead end). Not a safety criterion (the RSS check above is): a lane change that passes RSS but
     fails it is *yielded* (``yield_lane_change``), with the same response as an abort.

   The other cars' headings are taken relative to their own lane (the lane holding each car's
   centre, whose heading in the frame is ``atan(dc/ds)``,
   :meth:`~hgtp_sumo.road.lanes.LaneGrid.lane_slope`): where the frame passes askew across
   parallel lanes -- along an acceleration lane, from its centre to the centre of the lane the
   route continues in -- a car keeping its lane would otherwise seem to move sideways at
   ``v sin(slope)``, and RSS's lateral rule would brake the ego for every car passing in the lane
   beside it. A car off the route's lanes keeps its heading.

3. **Response** (least intrusive first): a lane change (a car *newly* shared) may go on only when
   every newly shared car passes at the commanded acceleration (and the courtesy criterion);
   otherwise it is *aborted* (``yield_lane_change`` when only courtesy failed): the
   ego steers back toward the centre of the lane its centre is in (the origin lane before its
   centre crosses the line; past the line this completes the change). Then the acceleration is
   capped at ``a_hi``: ``cap_accel`` (still >= 0), ``brake_comfort`` (down to -comfort),
   ``brake_emergency`` (down to -emergency; also when no acceleration is safe). A non-finite state
   of a car in range cannot be checked: the ego brakes at the comfort limit and keeps its lane
   (``unknown_state``). The lateral rule's bound restricts the headings of whatever response
   goes out, over its whole plan (``hold_lateral`` when the command itself broke it), like
   ad-rss-lib's lateral acceleration restriction; moving away is always allowed.

The replaced command is the first step of a response plan over the planner's horizon (held
acceleration, heading toward the lane centre or the planner's heading), so later drivers in the
same step (the ``optimizer`` human reads the ego's plan) see what the ego will actually do.
Kinematics of the response: net acceleration ``a`` (speed floored at 0),
``psi_{k+1} = psi_k + clip(psi_ref - psi_k, +-(b_lat / v) dt)``, ``s`` and ``d`` advanced with the mean
speed and heading of the step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numba import njit

from ..config.safety import SafetyConfig
from ..config.traffic import SUMO_PASSENGER_DECEL_MPS2
from ..dynamics import VehicleModel
from ..road import Road
from ..slot_init import slot_init
from ..types import Command, Observation, Plan, ShieldInfo
from .courtesy import N_CF, _crossing_time, _least_accel, cf_row
from .lane_end import MERGE_ROOM_M, LaneEnds, max_accel_to_stop
from .lateral import _lateral_safe_distance, _toward_bound
from .rss import _min_gap

#: The kinematic bicycle whose controls the response plan is written in (the planners' default).
_BICYCLE = VehicleModel()

# parameter vector layout of the kernels
(_RHO, _B_E, _B_C, _B_O, _RHO_O, _A_O, _B_OMIN, _GAP, _LAT_M, _B_LAT, _RANGE,
 _C_ON, _C_BSAFE, _C_WIN, _C_HOR, _DT_CMD, _C_LEAD_B,
 _L_ON, _L_MU, _L_ACC, _L_RHO_O, _L_B_O) = range(22)
_N_PARAMS = 22
_BISECT = 22  # (a_cmd + b_e) / 2^22 < 1e-5 m/s^2

#: Kinds of intervention, in increasing order of intrusiveness (``shield`` column values are
#: '+'-joined subsets, e.g. ``abort_lane_change+brake_comfort``).
KINDS = ("cap_accel", "brake_comfort", "brake_emergency", "hold_lateral", "yield_lane_change", "abort_lane_change",
         "unknown_state")

_ZERO_CF = (0.0,) * N_CF  # the row of a car whose model is unknown
_CF_IDS_MAX = 4096  # model objects the envelope keeps by id at most (SafetyEnvelope._cf_by_id)

#: How far below the envelope's bound [m/s^2] :meth:`SafetyEnvelope.safe_speed_mps` advises a
#: planner to stay (the bisection's tolerance and the round-off of a speed turned into an
#: acceleration, so that a plan at the advised speed passes the check).
ADVICE_MARGIN_MPS2 = 1e-3
#: Extra gap [m] over ``min_gap_m`` in the bound :meth:`SafetyEnvelope.safe_speed_mps` advises: a
#: planner at the advised speed then stays off the boundary of the rear-car rule, so that braking
#: is never needed to pass it and RSS's lateral rule does not see a dangerous situation with the
#: car it follows (which would hold the ego's lateral motion, its re-centring in its lane too).
ADVICE_GAP_MARGIN_M = 2.0
#: The least speed [m/s] of the probe of :meth:`SafetyEnvelope.lane_change_refusal` across the
#: road: its lateral stopping distance (> 3 m) then reaches across any lane beside the ego's.
_PROBE_REACH_MPS = 5.0
#: Below this speed [m/s] the side the ego's plan steers to is its merge intent (``_merging``).
_STEER_INTENT_MPS = 1.0

# kernel outcome codes of _assess
_OK, _NEW_UNSAFE, _NEW_DISCOURTEOUS = 0, 1, 2


def _params(cfg: SafetyConfig, dt_s: float = 0.1, apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2) -> np.ndarray:
    p = np.empty(_N_PARAMS)
    p[_C_LEAD_B] = apparent_decel_mps2
    c = cfg.courtesy
    p[_C_ON] = 1.0 if c.enabled else 0.0
    p[_C_BSAFE] = c.safe_decel_mps2
    p[_C_WIN] = c.reaction_window_s
    p[_C_HOR] = c.horizon_s
    p[_DT_CMD] = dt_s
    p[_RHO] = cfg.response_time_s
    p[_B_E] = cfg.ego_emergency_decel_mps2
    p[_B_C] = cfg.comfort_decel_mps2
    p[_B_O] = cfg.other_max_decel_mps2
    p[_RHO_O] = cfg.other_response_time_s
    p[_A_O] = cfg.other_accel_mps2
    p[_B_OMIN] = cfg.other_min_decel_mps2
    p[_GAP] = cfg.min_gap_m
    p[_LAT_M] = cfg.lateral_margin_m
    p[_B_LAT] = cfg.lateral_decel_mps2
    p[_RANGE] = cfg.range_m
    lat = cfg.lateral
    p[_L_ON] = 1.0 if lat.enabled else 0.0
    p[_L_MU] = lat.fluctuation_margin_m
    p[_L_ACC] = lat.accel_max_mps2
    p[_L_RHO_O] = lat.other_response_time_s
    p[_L_B_O] = lat.other_brake_min_mps2
    return p


@njit(cache=True, nogil=True)
def _extents(psi, length, width):
    c = abs(math.cos(psi))
    s = abs(math.sin(psi))
    return 0.5 * (length * c + width * s), 0.5 * (length * s + width * c)


@njit(cache=True, nogil=True)
def _ego_band(d, psi, v, hd, p):
    """Lateral extent of the ego widened by its lateral stopping distance toward its motion."""
    vl = v * math.sin(psi)
    ext = abs(vl) * p[_RHO] + vl * vl / (2.0 * p[_B_LAT])
    lo = d - hd
    hi = d + hd
    if vl > 0.0:
        hi += ext
    elif vl < 0.0:
        lo -= ext
    return lo, hi


@njit(cache=True, nogil=True)
def _shares(lo, hi, d_o, psi_o, v_o, hd_o, p):
    vl = v_o * math.sin(psi_o)
    olo = d_o - hd_o - p[_LAT_M]
    ohi = d_o + hd_o + p[_LAT_M]
    if vl > 0.0:
        ohi += vl * p[_RHO]
    else:
        olo += vl * p[_RHO]
    return lo < ohi and olo < hi


@njit(cache=True, nogil=True)
def _ahead_ok(gap, v_e, a, v_o, p):
    """Ego behind a car: ego keeps ``a`` for rho then brakes at b_e; the car brakes at b_o now."""
    return _min_gap(gap, v_e, a, p[_RHO], -p[_B_E], v_o, -p[_B_O], 0.0, -p[_B_O]) >= p[_GAP]


@njit(cache=True, nogil=True)
def _behind_ok(gap, v_e, a, v_o, p):
    """Ego entering in front of a car: the car accelerates for rho_o then brakes at b_omin; the
    ego keeps ``a`` for rho then brakes at the comfort limit."""
    return _min_gap(gap, v_o, p[_A_O], p[_RHO_O], -p[_B_OMIN], v_e, a, p[_RHO], -p[_B_C]) >= p[_GAP]


@njit(cache=True, nogil=True)
def _comfort_ok(gap, v_e, a, v_o, p):
    """The comfort tier: ego keeps ``a`` for rho then brakes at the comfort limit; the car keeps its
    speed. Fails first for slow or stopped cars ahead, so the ego starts braking gently early."""
    return _min_gap(gap, v_e, a, p[_RHO], -p[_B_C], v_o, 0.0, 0.0, 0.0) >= p[_GAP]


@njit(cache=True, nogil=True)
def _largest(ok_kind, gap, v_e, lo, hi, v_o, p):
    """Largest ``a`` in ``[lo, hi]`` passing the check ``ok_kind`` (0 RSS, 1 comfort), assuming
    ``hi`` fails and ``lo`` passes (monotone in ``a``)."""
    for _ in range(_BISECT):
        mid = 0.5 * (lo + hi)
        ok = _ahead_ok(gap, v_e, mid, v_o, p) if ok_kind == 0 else _comfort_ok(gap, v_e, mid, v_o, p)
        if ok:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, nogil=True)
def _assess(s0, d0, psi0, v0, d1, psi1, v1, ego_l, ego_w, a_cmd, others, cf, band, p):
    """Check a candidate command (see the module docstring).

    ``s0, d0, psi0, v0``: the ego now; ``d1, psi1, v1``: after the command; ``others`` (K, 6)
    ``[s, d, psi, v, L, W]`` (finite rows only); ``cf`` (K, N_CF) their car-following models
    (:mod:`hgtp_sumo.safety.courtesy` rows, model code 0 = unknown); ``band`` (K, 3) ``[lo, hi,
    ego_in]``: the lateral band [m] of each car's lane by the lane rule at its own ``s`` and 1.0
    when the ego's centre is in that lane by the lane rule at the ego's ``s`` (courtesy only;
    filled for the cars behind with a known model). Returns ``(code, a_hi, k_new, k_bound, k_lat,
    lat_lo, lat_hi)``: code ``_NEW_UNSAFE`` if a car the command newly shares a lane with fails at
    ``a_cmd`` (its row ``k_new``), else ``_NEW_DISCOURTEOUS`` if one behind fails only the courtesy
    criterion, else ``_OK`` (``k_new`` -1 then); ``a_hi`` the largest acceleration in
    ``[-b_e, a_cmd]`` that is RSS-safe against the shared cars ahead and, down to ``-comfort``, also
    passes the comfort tier (``-inf`` if no acceleration is RSS-safe; binding row ``k_bound``, -1 if
    none binds). Scalars, not output arrays: each array argument costs the call more than the
    tuple does.

    The lateral rule (:mod:`hgtp_sumo.safety.lateral`; when ``p[_L_ON]``): a car whose footprint
    is laterally apart from the ego's by less than RSS's lateral safe distance is checked as a
    car ahead (the longitudinal bound above) even if the lanes are not shared; when its
    longitudinal distance is unsafe too (a dangerous situation), the ego's lateral velocity
    ``d'`` [m/s] after the command is bounded to ``[lat_lo, lat_hi]`` (``-inf, inf`` when no car
    restricts it; the row of the car that binds most ``k_lat``, -1 if none).
    """
    k_new = -1
    k_bound = -1
    k_lat = -1
    lat_lo = -math.inf
    lat_hi = math.inf
    hs_e, hd_e = _extents(psi0, ego_l, ego_w)
    hs_e1, hd_e1 = _extents(psi1, ego_l, ego_w)
    lo1, hi1 = _ego_band(d1, psi1, v1, hd_e1, p)
    v_e = v0 * math.cos(psi0)
    if v_e < 0.0:
        v_e = 0.0
    b_e = p[_B_E]
    b_c = p[_B_C]
    a_hi = a_cmd
    code = _OK
    for k in range(others.shape[0]):
        so, do, psio, vo, lo_, wo = others[k, 0], others[k, 1], others[k, 2], others[k, 3], others[k, 4], others[k, 5]
        if abs(so - s0) > p[_RANGE]:
            continue
        hs_o, hd_o = _extents(psio, lo_, wo)
        # ``now``: the ego's body (not its widened extent) already shares the car's lane;
        # ``nxt``: its widened extent after the command does
        now = _shares(d0 - hd_e, d0 + hd_e, do, psio, vo, hd_o, p)
        nxt = _shares(lo1, hi1, do, psio, vo, hd_o, p)
        lat_unsafe = False
        if p[_L_ON] != 0.0 and (not now or (abs(do - d0) > p[_L_MU] and (s0 - hs_e) - (so + hs_o) < 0.0)):
            # RSS's lateral distance between the footprints now (negative once they overlap
            # laterally: then only for a car not behind the ego -- one behind in the lane it
            # holds is that car's responsibility -- and not on the ego's line, its centre within
            # the fluctuation margin: no side to keep away from), each car's lateral velocity
            # taken toward the other
            side = 1.0 if do > d0 else -1.0
            lat_gap = abs(do - d0) - hd_e - hd_o
            u_e = side * v0 * math.sin(psi0)
            u_o = -side * vo * math.sin(psio)
            lat_unsafe = lat_gap < _lateral_safe_distance(u_e, p[_RHO], p[_L_ACC], p[_B_LAT], u_o, p[_L_RHO_O],
                                                          p[_L_ACC], p[_L_B_O], p[_L_MU])
        if not (now or nxt or lat_unsafe):
            continue
        v_o = vo * math.cos(psio)
        if v_o < 0.0:
            v_o = 0.0
        if lat_unsafe:
            # dangerous when the longitudinal distance is unsafe too: side by side, or the
            # ego's rear-car rule (ahead) or the other's (behind) failing at the ego's speed
            gap_a = (so - hs_o) - (s0 + hs_e)
            gap_b = (s0 - hs_e) - (so + hs_o)
            if gap_a >= 0.0:
                lon_unsafe = not _ahead_ok(gap_a, v_e, 0.0, v_o, p)
            elif gap_b >= 0.0:
                lon_unsafe = not _behind_ok(gap_b, v_e, 0.0, v_o, p)
            else:
                lon_unsafe = True
            if lon_unsafe:
                bound = _toward_bound(side * v0 * math.sin(psi0), p[_B_LAT], p[_DT_CMD])
                if side > 0.0 and bound < lat_hi:
                    lat_hi = bound
                    k_lat = k
                elif side < 0.0 and -bound > lat_lo:
                    lat_lo = -bound
                    k_lat = k
        if so >= s0:
            gap = (so - hs_o) - (s0 + hs_e)
            if nxt and not now and code != _NEW_UNSAFE and not _ahead_ok(gap, v_e, a_cmd, v_o, p):
                code = _NEW_UNSAFE
                k_new = k
            a_k = a_hi
            # comfort tier, only above -comfort: brake gently early for slow or stopped cars
            if a_k > -b_c and not _comfort_ok(gap, v_e, a_k, v_o, p):
                a_k = -b_c if not _comfort_ok(gap, v_e, -b_c, v_o, p) else _largest(1, gap, v_e, -b_c, a_k, v_o, p)
            # RSS tier, down to emergency braking
            if not _ahead_ok(gap, v_e, a_k, v_o, p):
                if not _ahead_ok(gap, v_e, -b_e, v_o, p):
                    a_k = -math.inf
                else:
                    a_k = _largest(0, gap, v_e, -b_e, a_k, v_o, p)
            if a_k < a_hi:
                a_hi = a_k
                k_bound = k
        else:
            gap = (s0 - hs_e) - (so + hs_o)
            if nxt and not now and code != _NEW_UNSAFE and not _behind_ok(gap, v_e, a_cmd, v_o, p):
                code = _NEW_UNSAFE
                k_new = k
            elif (nxt and code == _OK and p[_C_ON] != 0.0 and cf[k, 0] != 0.0
                  and ((do - d0) * (d1 - d0) > 0.0 or (do - d0) * math.sin(psi1) > 0.0)):
                # courtesy (MOBIL's b_safe under the car's own model), the ego moving or heading
                # toward it (a heading turned toward the lane may not move the ego yet): until
                # the ego's centre is in its lane (SUMO's followers see it from then on), even once
                # the ego's body overlaps the lane
                t_x = _crossing_time(d0, d1, p[_DT_CMD], do, band[k, 0], band[k, 1], p[_C_WIN])
                # the ego's commanded braking counts, not its acceleration (a car ahead may cap it)
                a_e = a_cmd if a_cmd < 0.0 else 0.0
                if (band[k, 2] == 0.0
                        and _least_accel(gap, v_e, a_e, p[_RHO], v_o, cf[k], t_x, p[_C_HOR], p[_C_LEAD_B]) < -p[_C_BSAFE]):
                    code = _NEW_DISCOURTEOUS
                    k_new = k
    return code, a_hi, k_new, k_bound, k_lat, lat_lo, lat_hi


@njit(cache=True, nogil=True)
def _respond(x0, a, psi_ref_mode, c_lane, plan_psi, n_steps, dt, gain, psi_max, lat_acc, wheelbase, drag, lat_lo,
             lat_hi, out, out_u):
    """Response states ``out`` (n_steps + 1, 4) from ``x0`` with net acceleration ``a``; lateral:
    mode 0 follows ``plan_psi`` (n_steps,) headings, mode 1 steers toward ``d = c_lane``; either
    heading is then bounded so that the lateral velocity ``v sin(psi)`` after the first step lies
    in ``[lat_lo, lat_hi]`` [m/s] (the lateral rule; +-inf: unbounded), a bound that relaxes
    toward zero by ``lat_acc * dt`` a step (lateral braking, :func:`~hgtp_sumo.safety.lateral._toward_bound`).
    ``out_u`` (n_steps, 2): the kinematic bicycle's ``[steer, accel]`` that reproduce it (steer
    from the heading rate, accel = net acceleration + drag), for drivers that read the ego's plan."""
    out[0, 0] = x0[0]
    out[0, 1] = x0[1]
    out[0, 2] = x0[2]
    out[0, 3] = x0[3]
    for k in range(n_steps):
        s, d, psi, v = out[k, 0], out[k, 1], out[k, 2], out[k, 3]
        if psi_ref_mode == 1:
            e = gain * (d - c_lane)
            psi_ref = -min(max(e, -psi_max), psi_max)
            rate = lat_acc / max(v, 1.0)
            dpsi = min(max(psi_ref - psi, -rate * dt), rate * dt)
            psi1 = psi + dpsi
        else:
            psi1 = plan_psi[k]
        v1 = v + a * dt
        if v1 < 0.0:
            dist = 0.5 * v * v / (-a) if a < 0.0 else 0.0
            v1 = 0.0
        else:
            dist = 0.5 * (v + v1) * dt
        if v1 > 0.0:
            if lat_hi < v1 and v1 * math.sin(psi1) > lat_hi:
                psi1 = math.asin(max(lat_hi, -v1) / v1)
            if lat_lo > -v1 and v1 * math.sin(psi1) < lat_lo:
                psi1 = math.asin(min(lat_lo, v1) / v1)
        # the next step's bound: an ego braking laterally at lat_acc from this one
        lat_hi = _toward_bound(lat_hi, lat_acc, dt)
        lat_lo = -_toward_bound(-lat_lo, lat_acc, dt)
        ph = 0.5 * (psi + psi1)
        out[k + 1, 0] = s + dist * math.cos(ph)
        out[k + 1, 1] = d + dist * math.sin(ph)
        out[k + 1, 2] = psi1
        out[k + 1, 3] = v1
        out_u[k, 0] = math.atan(wheelbase * (psi1 - psi) / dt / max(v, 1.0))
        out_u[k, 1] = (v1 - v) / dt + drag * v * v


@slot_init
@dataclass(frozen=True, slots=True)
class Decision:
    """What the envelope did with one command: ``info`` is None when it let it through."""

    command: Command
    info: ShieldInfo | None


class SafetyEnvelope:
    """Checker and proper response for one ego (module docstring).

    ``road`` gives the lanes (the abort target is the centre of the lane holding the ego's centre,
    among the lanes present at the ego's ``s``);
    ``dt_s`` is the simulation step; ``ego_length_m``/``ego_width_m`` the ego's footprint;
    ``apparent_decel_mps2`` the ego's deceleration as SUMO's cars assume it (its vType's
    ``apparentDecel``; the courtesy criterion's Krauss followers keep their gap by it).
    """

    def __init__(self, cfg: SafetyConfig, road: Road, dt_s: float, ego_length_m: float, ego_width_m: float,
                 wheelbase_m: float = _BICYCLE.wheelbase_m, drag_per_m: float = _BICYCLE.drag_per_m,
                 apparent_decel_mps2: float = SUMO_PASSENGER_DECEL_MPS2):
        self.cfg = cfg
        self.road = road
        self.dt_s = float(dt_s)
        self.ego_length_m = float(ego_length_m)
        self.ego_width_m = float(ego_width_m)
        self.wheelbase_m = float(wheelbase_m)
        self.drag_per_m = float(drag_per_m)
        if not (math.isfinite(apparent_decel_mps2) and apparent_decel_mps2 > 0.0):
            raise ValueError(f"apparent_decel_mps2: expected a finite value > 0, got {apparent_decel_mps2!r}")
        self.params = _params(cfg, self.dt_s, float(apparent_decel_mps2))
        self._advice_params = self.params.copy()
        self._advice_params[_GAP] += ADVICE_GAP_MARGIN_M
        self._cf_rows: dict = {}  # CarFollowing -> its kernel row (tuple), built once per model
        #: id(CarFollowing) -> (it, its row): the rows of the model objects seen (kept alive here, so
        #: an id is never another object's), looked up without hashing the model's fields
        self._cf_by_id: dict[int, tuple] = {}
        self._others = np.empty((8, 6))  # the rows of the cars in range (_situation)
        #: the same buffer as a flat memoryview (six item writes a row cost less than one numpy
        #: row assignment from a tuple)
        self._flat = memoryview(self._others).cast("B").cast("d")
        self._views: list[np.ndarray] = []  # self._others[:k] by k (the rows handed out per step)
        self._sit_obs: Observation | None = None  # the observation of the rows kept (_situation)
        self._sit_ego = ""
        self._sit: tuple = ()
        self._zero_cf = np.zeros((8, N_CF))  # the models and bands when none is known (_situation)
        self._zero_band = np.zeros((8, 3))
        self.lane_ends = LaneEnds(road)
        self._lane_ends_any = self.lane_ends.any
        #: the lanes along ``s`` where they may run askew to the reference line (None: one
        #: cross-section everywhere, every lane parallel to it)
        grid = road.lane_grid
        self._askew = grid if grid.n_nodes > 1 else None

    def __getstate__(self) -> dict:
        state = {k: getattr(self, k) for k in self.__dict__ if k != "_flat"}
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._flat = memoryview(self._others).cast("B").cast("d")  # a memoryview does not pickle

    def warm_up(self) -> None:
        """Compile (or load) the kernels outside any deadline."""
        x = np.array([0.0, 0.0, 0.0, 20.0])
        oth = np.array([[30.0, 0.0, 0.0, 20.0, 4.5, 1.8], [-30.0, 0.0, 0.0, 20.0, 4.5, 1.8]])
        cf = np.zeros((2, N_CF))
        band = np.zeros((2, 3))
        _assess(0.0, 0.0, 0.0, 20.0, 0.0, 0.0, 20.0, 4.5, 1.8, 0.0, oth, cf, band, self.params)
        cf[1] = (1.0, 2.6, 4.5, 9.0, 1.0, 2.5, 30.0, 4.0)  # the courtesy kernels too
        band[1] = (1.75, 5.25, 0.0)
        _assess(0.0, 0.0, 0.0, 20.0, 1.0, 0.1, 20.0, 4.5, 1.8, 0.0, oth + [[0, 3.5, 0, 0, 0, 0]], cf, band,
                self.params)
        out, out_u = np.empty((2, 4)), np.empty((1, 2))
        for mode in (0, 1):
            _respond(x, -1.0, mode, 0.0, np.zeros(1), 1, 0.1, 0.1, 0.1, 0.1, 3.0, 0.0, -1.0, 1.0, out, out_u)

    # ------------------------------------------------------------------ situation extraction
    def _situation(self, obs: Observation, ego_id: str
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str], list[str]]:
        """Others in range as (K, 6) rows ``[s, d, psi, v, L, W]``, their car-following models
        (K, N_CF) (:func:`~hgtp_sumo.safety.courtesy.cf_row`; zeros where unknown), their lane
        bands (K, 3) ``[lo, hi, ego_in]`` (:meth:`_band`; for the cars behind with a known model,
        zeros elsewhere), their ids, and the ids of cars in range whose state is not finite. The
        rows are a view of the envelope's buffer, valid until the next call (a row write is cheaper
        than converting a list); when no model is known the models and bands are shared all-zero
        arrays of at least K rows (the kernel reads rows below K only). Kept for the observation
        last asked about: the speed advice (:meth:`safe_speed_mps`) and the check of a step
        (:meth:`intervention`) read one observation, and the second gets the first's rows."""
        if obs is self._sit_obs and ego_id == self._sit_ego:
            return self._sit
        me = obs.vehicles[ego_id]
        s_e = me.s_m
        out = self._others
        flat = self._flat
        ids: list[str] = []
        bad: list[str] = []
        cfs: list[tuple] = []
        known = False
        rows = self._cf_rows
        by_id = self._cf_by_id
        zero = _ZERO_CF
        rng = self.cfg.range_m
        isfinite = math.isfinite
        for vid, st in obs.vehicles.items():
            if vid == ego_id:
                continue
            s = st.s_m
            if not isfinite(s + st.d_m + st.heading_rad + st.speed_mps):  # any NaN or inf
                bad.append(vid)
                continue
            if abs(s - s_e) > rng:
                continue
            k = len(ids)
            if k == out.shape[0]:
                grown = np.empty((2 * k, 6))
                grown[:k] = out
                out = self._others = grown
                flat = self._flat = memoryview(grown).cast("B").cast("d")
                self._views = []
            b = 6 * k
            flat[b] = s
            flat[b + 1] = st.d_m
            flat[b + 2] = st.heading_rad
            flat[b + 3] = st.speed_mps
            flat[b + 4] = st.length_m
            flat[b + 5] = st.width_m
            ids.append(vid)
            cf = st.car_following
            if cf is None:
                cfs.append(zero)
            else:
                known = True
                got = by_id.get(id(cf))
                if got is None:
                    row = rows.get(cf)
                    if row is None:
                        buf = np.empty(N_CF)
                        cf_row(cf, buf)
                        row = rows[cf] = tuple(buf.tolist())
                    if len(by_id) >= _CF_IDS_MAX:  # model objects made afresh per step: keep it bounded
                        by_id.clear()
                    got = by_id[id(cf)] = (cf, row)
                cfs.append(got[1])
        n = len(ids)
        if self._askew is not None and n:
            # headings relative to each car's own lane: where the frame passes askew across
            # parallel lanes (from one lane's centre to another's), a car keeping its lane would
            # otherwise seem to move sideways at v sin(slope), toward or away from the ego
            out[:n, 2] -= np.arctan(self._askew.lane_slope(out[:n, 0], out[:n, 1]))
        views = self._views
        while len(views) <= n:
            views.append(out[:len(views)])
        if not known:  # all zeros, never written: the shared buffers (rows beyond K unread)
            if self._zero_cf.shape[0] < n:
                self._zero_cf = np.zeros((2 * n, N_CF))
                self._zero_band = np.zeros((2 * n, 3))
            sit = (views[n], self._zero_cf, self._zero_band, ids, bad)
            self._sit_obs, self._sit_ego, self._sit = obs, ego_id, sit
            return sit
        cf_arr = np.array(cfs, dtype=np.float64)
        band = np.zeros((n, 3))
        if self.cfg.courtesy.enabled:
            ego_lane = None
            for k, vid in enumerate(ids):
                st = obs.vehicles[vid]
                if cf_arr[k, 0] != 0.0 and st.s_m < s_e:
                    if ego_lane is None:
                        ego_lane = self._ego_lane(me.s_m, me.d_m)
                    band[k] = self._band(st.s_m, st.d_m, ego_lane[0])
        sit = (views[n], cf_arr, band, ids, bad)
        self._sit_obs, self._sit_ego, self._sit = obs, ego_id, sit
        return sit

    def _ego_lane(self, s_m: float, d_m: float) -> tuple[float, float]:
        """``(centre, width)`` [m] of the lane holding the ego's centre by the lane rule at its own
        ``s`` (:meth:`Road.lanes_near`, so an ego on an on-ramp's approach is in the ramp's lane)."""
        here = self.road.lanes_near(s_m, d_m)
        j = here.lane_of(d_m, clamp=True)
        return here.centers_m[j], here.widths_m[j]

    def _band(self, s_m: float, d_m: float, ego_centre_m: float) -> tuple[float, float, float]:
        """The lateral band ``[lo, hi]`` [m] of the lane holding a car at ``(s, d)`` by the lane
        rule at its own ``s`` (:func:`~hgtp_sumo.road.lanes.lane_rule`: borders halfway between
        facing lane edges, the outer lanes to their edge), and 1.0 when ``ego_centre_m`` (the
        centre of the ego's lane at the ego's ``s``, :meth:`_ego_lane`) is in it."""
        ls = self.road.lanes_near(s_m, d_m)
        c, w = ls.centers_m, ls.widths_m
        j = ls.lane_of(d_m, clamp=True)
        lo = c[j] - 0.5 * w[j] if j == 0 else 0.5 * ((c[j - 1] + 0.5 * w[j - 1]) + (c[j] - 0.5 * w[j]))
        hi = c[j] + 0.5 * w[j] if j == len(c) - 1 else 0.5 * ((c[j] + 0.5 * w[j]) + (c[j + 1] - 0.5 * w[j + 1]))
        return lo, hi, 1.0 if lo <= ego_centre_m < hi else 0.0

    def own_lane_ends(self, s_m: float, d_m: float, speed_mps: float) -> bool:
        """True when the lane holding the ego (:meth:`_ego_lane`) is gone
        ``courtesy.lane_end_lookahead_s`` of travel ahead (an acceleration lane that ends; the
        tactical layer's test, ``tactical/terms.py``): the courtesy criterion is waived then, so
        the ego is not made to yield until SUMO freezes it at the dead end (RSS still gates)."""
        la = self.cfg.courtesy.lane_end_lookahead_s
        if la <= 0.0:
            return False
        c, w = self._ego_lane(s_m, d_m)
        ahead = self.road.lanes_near(s_m + max(speed_mps, 0.0) * la, c)
        return not any(abs(c - ca) < 0.5 * w for ca in ahead.centers_m)

    def _merging(self, s_m: float, d_m: float, cmd: Command, speed_mps: float = math.inf) -> bool:
        """True when the command -- its plan's last lateral position, else its next position or
        heading (a car standing still cannot turn yet), and for an ego slower than
        :data:`_STEER_INTENT_MPS` the side its plan steers to (standing, its heading says nothing
        of where it wants to go) -- moves the ego's centre toward the lane beside its own and that
        lane runs farther than its own (a merge out of a lane that ends)."""
        plan = cmd.plan
        toward = 0.0
        if plan is not None and plan.states.shape[0] > 1:
            toward = float(plan.states[-1, 1]) - d_m
        if abs(toward) < 0.05 and speed_mps < _STEER_INTENT_MPS and plan is not None and plan.controls.shape[0] > 0:
            steer = float(plan.controls[:, 0].sum())
            if abs(steer) > 1e-3:
                toward = steer
        if abs(toward) < 0.05:
            toward = _toward(d_m, cmd.d_m, cmd.heading_rad)
        if toward == 0.0:
            return False
        c, w = self._ego_lane(s_m, d_m)
        side = c + (w if toward > 0.0 else -w)
        if self.road.lanes_at(s_m).lane_of(side) < 0:
            return False
        return self.lane_ends.end_s(s_m, side) > self.lane_ends.end_s(s_m, d_m)

    def _crosses_before_stop(self, s_m: float, d_m: float, speed_mps: float, d1_m: float, heading_rad: float,
                             accel_mps2: float) -> bool:
        """True when the ego, moving from ``d_m`` toward ``d1_m`` at ``heading_rad`` and braking at
        ``accel_mps2`` from ``speed_mps``, gets its centre across the border of its lane before it
        stops (the lateral reach of its stopping distance; always when not braking)."""
        if accel_mps2 >= 0.0:
            return True
        toward = _toward(d_m, d1_m, heading_rad)
        if toward == 0.0:
            return False
        c, w = self._ego_lane(s_m, d_m)
        border = c + 0.5 * w if toward > 0.0 else c - 0.5 * w
        stop_m = speed_mps * speed_mps / (-2.0 * accel_mps2)
        return stop_m * abs(math.sin(heading_rad)) >= abs(border - d_m)

    def _lane_end_accel(self, s_m: float, d1_m: float, speed_mps: float, merging: bool) -> tuple[float, float]:
        """``(largest acceleration [m/s^2], distance of the ego's front to the end [m])`` the end of
        the lane holding the ego's centre after this step (at ``d1_m``) allows
        (:mod:`hgtp_sumo.safety.lane_end`): RSS's rear-car rule against a stopped obstacle
        :data:`~hgtp_sumo.safety.lane_end.MERGE_ROOM_M` short of the end, or ``min_gap_m`` short
        while ``merging``; ``(inf, inf)`` when that lane runs to the route's end."""
        if not self.lane_ends.any:
            return math.inf, math.inf
        s_end = self.lane_ends.end_s(s_m, d1_m)
        if not math.isfinite(s_end):
            return math.inf, math.inf
        cfg = self.cfg
        to_end = s_end - s_m - 0.5 * self.ego_length_m
        gap = to_end - cfg.min_gap_m - (0.0 if merging else MERGE_ROOM_M)
        return max_accel_to_stop(gap, speed_mps, cfg.response_time_s, cfg.ego_emergency_decel_mps2), to_end

    # ------------------------------------------------------------------------- speed advice
    def safe_speed_mps(self, obs: Observation, ego_id: str, accel_max_mps2: float,
                       last: Command | None = None) -> float:
        """The largest speed [m/s] after one step that the envelope's longitudinal check lets
        ``ego_id`` reach while it keeps its lateral position and heading: ``v0 + a_hi dt`` with
        ``a_hi`` the bound :func:`_assess` puts on a command of ``accel_max_mps2`` (the comfort
        and RSS tiers for the cars ahead in the lanes its body and its lateral motion share, and
        RSS's lateral rule) with :data:`ADVICE_GAP_MARGIN_M` more than ``min_gap_m`` to keep, and
        for an ego slower than :data:`_STEER_INTENT_MPS` the stop the end of its lane asks for
        (:meth:`_lane_end_accel`, merging when ``last``, the planner's own command at the step
        before, merges out of the lane), less :data:`ADVICE_MARGIN_MPS2`. ``inf`` when nothing
        binds below
        ``accel_max_mps2``; the most it can brake, ``v0 - ego_emergency_decel dt`` floored at 0,
        when no acceleration is safe. A planner that keeps its plan at or below it is not capped
        by the envelope for the cars it already shares a lane with (the planner's side of the same
        rule, :class:`~hgtp_sumo.policies.shield.ShieldedPolicy`)."""
        me = obs.vehicles[ego_id]
        s0, d0, psi0, v0 = me.s_m, me.d_m, me.heading_rad, me.speed_mps
        if not math.isfinite(s0 + d0 + psi0 + v0):
            return math.inf
        others, cf, band, _, bad = self._situation(obs, ego_id)
        if bad:
            return math.inf
        a_max = float(accel_max_mps2)
        a_hi = a_max
        if others.shape[0]:
            a_hi = _assess(s0, d0, psi0, v0, d0, psi0, v0, self.ego_length_m, self.ego_width_m, a_max, others, cf,
                           band, self._advice_params)[1]
        if self.lane_ends.any and v0 < _STEER_INTENT_MPS:
            # standing at the end of its lane: the lane end's stop too (merging by the planner's
            # own command at the step before); not while it moves, where the check's choice of
            # that stop depends on the lane change the command makes, unknown before it plans
            merging = last is not None and self._merging(s0, d0, last, v0)
            a_hi = min(a_hi, self._lane_end_accel(s0, d0, v0, merging)[0])
        if a_hi >= a_max:
            return math.inf
        if math.isinf(a_hi):
            a_hi = -self.cfg.ego_emergency_decel_mps2
        return max(v0 + (a_hi - ADVICE_MARGIN_MPS2) * self.dt_s, 0.0)

    def lane_change_refusal(self, obs: Observation, ego_id: str, side: float, lateral_speed_mps: float,
                            accel_mps2: float) -> str:
        """The kind of refusal (``abort_lane_change`` or ``yield_lane_change``; '' when none) the
        gate of :meth:`intervention` gives a lane change of ``ego_id`` into the lane beside its
        own on ``side`` (> 0 left, < 0 right), begun now at ``lateral_speed_mps`` [m/s] (>= 0,
        toward that side) and ``accel_mps2``: the cars whose centre is in that lane, each taken as
        newly shared (as when the ego's widened extent reaches them), under the same RSS checks
        and courtesy criterion (waived while the ego's own lane ends, :meth:`own_lane_ends`), the
        crossing time from that lateral speed. A car the ego's body already shares is not
        checked, as in the gate; '' when there is no lane on that side or its state is not finite.
        """
        me = obs.vehicles[ego_id]
        s0, d0, psi0, v0 = me.s_m, me.d_m, me.heading_rad, me.speed_mps
        if not math.isfinite(s0 + d0 + psi0 + v0 + lateral_speed_mps + accel_mps2) or side == 0.0:
            return ""
        others, cf, band, _, bad = self._situation(obs, ego_id)
        if bad or others.shape[0] == 0:
            return ""
        lanes = self.road.lanes_near(s0, d0)
        j = lanes.lane_of(d0, clamp=True) + (1 if side > 0.0 else -1)
        if not 0 <= j < lanes.n_lanes:
            return ""
        c, w = float(lanes.centers_m[j]), float(lanes.widths_m[j])
        rows = [k for k in range(others.shape[0]) if abs(others[k, 1] - c) < 0.5 * w]
        if not rows:
            return ""
        sgn = 1.0 if side > 0.0 else -1.0
        dt = self.dt_s
        d1 = d0 + sgn * max(float(lateral_speed_mps), 0.0) * dt
        # a heading across the road at no less than _PROBE_REACH_MPS (the speed after the step
        # only widens the ego's extent in the kernel): that extent reaches every car of the lane
        # beside it (only those are passed), so each is checked as newly shared
        psi1 = sgn * 0.5 * math.pi
        v1 = max(v0 + float(accel_mps2) * dt, _PROBE_REACH_MPS)
        code = _assess(s0, d0, psi0, v0, d1, psi1, v1, self.ego_length_m, self.ego_width_m, float(accel_mps2),
                       np.ascontiguousarray(others[rows]), np.ascontiguousarray(cf[rows]),
                       np.ascontiguousarray(band[rows]), self.params)[0]
        if code == _NEW_DISCOURTEOUS and self.own_lane_ends(s0, d0, v0):
            code = _OK
        return "abort_lane_change" if code == _NEW_UNSAFE else "yield_lane_change" if code == _NEW_DISCOURTEOUS else ""

    # ------------------------------------------------------------------------------- decide
    def decide(self, obs: Observation, ego_id: str, cmd: Command) -> Decision:
        """Check ``cmd`` of ``ego_id`` at ``obs`` and return it or its replacement."""
        decision = self.intervention(obs, ego_id, cmd)
        return Decision(cmd, None) if decision is None else decision

    def intervention(self, obs: Observation, ego_id: str, cmd: Command) -> Decision | None:
        """:meth:`decide`, with None when ``cmd`` goes through unchanged (the per-step path: no
        :class:`Decision` is built for a command let through)."""
        me = obs.vehicles[ego_id]
        dt = self.dt_s
        s0, d0, psi0, v0 = me.s_m, me.d_m, me.heading_rad, me.speed_mps
        if not math.isfinite(s0 + d0 + psi0 + v0):
            return None  # nothing to reason from; the loop rejects what follows
        a_cmd = (cmd.speed_mps - v0) / dt
        others, cf, band, ids, bad = self._situation(obs, ego_id)
        if bad:
            x0 = np.array([s0, d0, psi0, v0])
            return self._replace(obs, ego_id, cmd, x0, min(-self.cfg.comfort_decel_mps2, a_cmd), True, ("unknown_state",),
                                 bad[0], f"state of '{bad[0]}' is not finite: braking, keeping the lane", a_cmd)
        p = self.params
        # the lateral rule's bounds on the lateral velocity (a property of the state, not of the
        # command: the re-checks below leave them as they are)
        code, a_hi, k_new, k_bound, k_lat, lat_lo, lat_hi = _assess(
            s0, d0, psi0, v0, cmd.d_m, cmd.heading_rad, cmd.speed_mps, self.ego_length_m, self.ego_width_m, a_cmd,
            others, cf, band, p)
        v_lat = cmd.speed_mps * math.sin(cmd.heading_rad)
        hold = v_lat > lat_hi + 1e-9 or v_lat < lat_lo - 1e-9
        # courtesy waived while the ego's own lane ends: tested only when it is what failed (the
        # same decision as waiving it in the kernel: a_hi and the RSS codes do not depend on it)
        if code == _NEW_DISCOURTEOUS and self.own_lane_ends(s0, d0, v0):
            code = _OK
        if self._lane_ends_any:
            merging = code == _OK and self._merging(s0, d0, cmd, v0)
            a_end, gap_end = self._lane_end_accel(s0, cmd.d_m, v0, merging)
        else:  # every lane runs to the route's end (_lane_end_accel's first case)
            merging, a_end, gap_end = False, math.inf, math.inf
        if code == _OK and min(a_hi, a_end) >= a_cmd and not hold:
            return None
        lat = (lat_lo, lat_hi)
        x0 = np.array([s0, d0, psi0, v0])
        lat_who = ids[k_lat] if k_lat >= 0 else ""
        parts: list[str] = []
        reasons: list[str] = []
        who = ""
        abort = code != _OK
        if abort:
            who = ids[k_new]
            behind = others[k_new, 0] < me.s_m
            if code == _NEW_UNSAFE:
                parts.append("abort_lane_change")
                reasons.append(f"lane change unsafe to '{who}' ({'behind' if behind else 'ahead'} in the target lane)")
            else:
                parts.append("yield_lane_change")
                reasons.append(f"lane change yields to '{who}' (behind in the target lane): its car-following model "
                               f"would brake harder than {self.cfg.courtesy.safe_decel_mps2:g} m/s^2 (courtesy)")
            # re-check with the ego steering back toward the centre of the lane it is in
            r1 = self._rollout(x0, a_cmd, True, cmd, 1, lat)[0][1]
            _, a_hi, k_new, k_bound, _, _, _ = _assess(s0, d0, psi0, v0, r1[1], r1[2], r1[3], self.ego_length_m,
                                                      self.ego_width_m, a_cmd, others, cf, band, p)
            a_end, gap_end = self._lane_end_accel(s0, float(r1[1]), v0, False)
        a_exec = a_cmd
        steer_back = abort
        if a_end < min(a_hi, a_cmd):  # the end of the ego's lane binds (safety/lane_end.py)
            if math.isinf(a_end):
                a_exec = -self.cfg.ego_emergency_decel_mps2
                reasons.append(f"its lane ends {gap_end:.1f} m ahead: emergency braking")
            else:
                a_exec = a_end
                reasons.append(f"RSS distance to the end of its lane ({gap_end:.1f} m ahead): acceleration "
                               f"{a_cmd:+.2f} -> {a_end:+.2f} m/s^2")
            a_exec = min(a_exec, a_cmd)
            parts.append(_stage(a_exec, self.cfg))
            if merging and not self._crosses_before_stop(s0, d0, v0, cmd.d_m, cmd.heading_rad, a_exec):
                merging = False  # braking, it would stop across the line: no merge this step
                a_end, gap_end = self._lane_end_accel(s0, cmd.d_m, v0, False)
                a_exec = min(a_exec, a_end if math.isfinite(a_end) else -self.cfg.ego_emergency_decel_mps2)
                parts[-1] = _stage(a_exec, self.cfg)
            if not merging:
                steer_back = True  # it stops in its lane, not across the line where cars pass
            else:
                # the gate passed the lane change at the commanded acceleration: re-check the
                # cars it enters in front of with the braking the lane end asks for
                v1 = max(v0 + a_exec * dt, 0.0)
                code2, _, k_new, k_bound, _, _, _ = _assess(s0, d0, psi0, v0, cmd.d_m, cmd.heading_rad, v1,
                                                            self.ego_length_m, self.ego_width_m, a_exec, others,
                                                            cf, band, p)
                if code2 == _NEW_UNSAFE:
                    steer_back = True
                    who = ids[k_new]
                    parts.insert(0, "abort_lane_change")
                    reasons.insert(0, f"lane change unsafe to '{who}' with the braking its lane's end asks for")
        elif a_hi < a_cmd:
            bound = ids[k_bound] if k_bound >= 0 else ""
            who = who or bound
            if math.isinf(a_hi):
                a_exec = -self.cfg.ego_emergency_decel_mps2
                reasons.append(f"no safe acceleration behind '{bound}': emergency braking")
            else:
                a_exec = a_hi
                reasons.append(f"RSS distance to '{bound}' ahead: acceleration {a_cmd:+.2f} -> {a_hi:+.2f} m/s^2")
            a_exec = min(a_exec, a_cmd)  # never less braking than the driver's own command
            parts.append(_stage(a_exec, self.cfg))
        if hold:
            parts.append("hold_lateral")
            who = who or lat_who
            reasons.append(f"lateral distance to '{lat_who}' unsafe while its longitudinal distance is: lateral "
                           f"velocity {v_lat:+.2f} m/s bounded to [{lat[0]:+.2f}, {lat[1]:+.2f}] m/s")
        return self._replace(obs, ego_id, cmd, x0, a_exec, steer_back, tuple(parts), who, "; ".join(reasons), a_cmd,
                             lat)

    # ----------------------------------------------------------------------------- response
    def _rollout(self, x0: np.ndarray, a: float, steer_back: bool, cmd: Command, n_steps: int,
                 lat: tuple[float, float] = (-math.inf, math.inf)) -> tuple[np.ndarray, np.ndarray]:
        """States (n_steps + 1, 4) and controls (n_steps, 2) of the response (see ``_respond``;
        ``lat``: the lateral rule's ``[lo, hi]`` bounds on the lateral velocity [m/s])."""
        cfg = self.cfg
        plan = cmd.plan
        if plan is not None and plan.states.shape[0] >= n_steps + 1 and abs(plan.dt_s - self.dt_s) < 1e-12:
            plan_psi = np.ascontiguousarray(plan.states[1:n_steps + 1, 2], dtype=np.float64)
        else:
            plan_psi = np.full(n_steps, cmd.heading_rad)
        out = np.empty((n_steps + 1, 4))
        out_u = np.empty((n_steps, 2))
        _respond(x0, float(a), 1 if steer_back else 0, self._lane_centre(float(x0[0]), float(x0[1])), plan_psi, n_steps,
                 self.dt_s, cfg.abort_lateral_gain_rad_per_m, cfg.abort_max_heading_rad, cfg.lateral_decel_mps2,
                 self.wheelbase_m, self.drag_per_m, float(lat[0]), float(lat[1]), out, out_u)
        return out, out_u

    def _lane_centre(self, s_m: float, d_m: float) -> float:
        """Centre [m] of the lane holding ``d_m`` at ``s_m`` (the nearest lane when off the road)."""
        road = self.road
        if road.is_straight:  # the same lanes everywhere
            lane = road.lane_of(d_m)
            centres = road.lane_centers_m
            if lane < 0:
                lane = min(range(len(centres)), key=lambda i: abs(centres[i] - d_m))
            return float(centres[lane])
        lanes = road.lanes_near(s_m, d_m)  # a car on an on-ramp: its ramp lane
        lane = lanes.lane_of(d_m)
        if lane < 0:
            lane = lanes.nearest(d_m)
        return float(lanes.centers_m[lane])

    def _replace(self, obs: Observation, ego_id: str, cmd: Command, x0: np.ndarray, a: float, steer_back: bool,
                 parts: tuple[str, ...], who: str, reason: str, a_cmd: float,
                 lat: tuple[float, float] = (-math.inf, math.inf)) -> Decision:
        plan = cmd.plan
        n = max(plan.controls.shape[0] if plan is not None else 0, 1)
        if plan is not None and abs(plan.dt_s - self.dt_s) > 1e-12:
            n = 1
        X, U = self._rollout(x0, a, steer_back, cmd, n, lat)
        new_plan = Plan(ego_id, obs.time_s, self.dt_s, X, U)
        info = ShieldInfo(kind="+".join(parts), reason=reason, vehicle_id=who, planned_accel_mps2=float(a_cmd),
                          accel_mps2=float(a))
        nx = X[1]
        new = Command(float(nx[0]), float(nx[1]), float(nx[2]), float(nx[3]), float(a), float(U[0, 0]), new_plan,
                      cmd.predictions if cmd.predictions is not None else MappingProxyType({}), cmd.replan, info)
        return Decision(new, info)


def _toward(d_m: float, d1_m: float, heading_rad: float) -> float:
    """Which way [sign] a command moves the ego's centre laterally: by its next position, else its
    heading (a car standing still cannot turn yet); 0 when neither moves it."""
    return d1_m - d_m if d1_m != d_m else math.sin(heading_rad)


def _stage(a: float, cfg: SafetyConfig) -> str:
    if a >= 0.0:
        return "cap_accel"
    if a >= -cfg.comfort_decel_mps2 - 1e-9:
        return "brake_comfort"
    return "brake_emergency"
