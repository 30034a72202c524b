"""Named, weighted tactical reward terms with analytic gradients (numba kernels).

Notation: ``x = [s, d, psi, v, ...]`` the state of the car whose reward this is ("self"),
``y`` the other car's state at the same step, ``u = [delta, a]`` self's control, ``sig(z) =
1 / (1 + exp(-z))``. Lane centres ``c_l``, lane width ``w`` and road edges ``e_lo < e_hi`` come
from the road. Per step (Fisac et al. 2019, Sec. III-C, with the authors' feature shapes)::

    lane      = W_lane  * sum_l g_l exp(-(d - c_l)^2 / (2 sigma_lane^2))
    edge      = W_edge  * [sig(k (d - e_hi)) + sig(k (e_lo - d))],  k = ln(1/c_ref - 1) / dist_ref
    speed     = W_speed * (v - v_goal)^2
    other_car = W_other * exp(-(l^2 / sigma_long^2 + q^2 / sigma_lat^2) / 2)
                with [l, q] = R(-psi_y) [s - s_y, d - d_y]  (a Gaussian oriented with the other car)
    behind    = W_behind * sig(b (dd + h)) sig(-b (dd - h)) sig(b (s_y - s)),  dd = d - d_y
                (~W_behind when in the other's lane and behind it)
    control   = W_control * ((delta / delta_ref)^2 + (a / a_ref)^2)
    terminal  = W_terminal * V(g(x_M^leader, x_M^follower))
                g = [s_L - s_F, d_L, v_L - v_F] (3D) or [s_L - s_F, d_L, d_F, v_L - v_F] (4D),
                each d mapped onto the table's lanes, sgn (d - off), per dimension (:func:`_terminal_reward`)
                or, for a belief over hypotheses m (a *packed mixture*, see below),
                W_terminal * sum_m w_m V_m(g_m(x_M^leader, x_M^follower)), each table on its own
                projection g_m (3D or 4D); the gradient is the w-weighted sum of theirs.

Other cars (the scene's K others, :mod:`hgtp_sumo.scene`): each predicted car ``o`` adds the
same ``other_car`` term with its predicted state ``y_o(k)`` in place of ``y`` (into the same term
slots), to both cars' rewards, and a ``behind`` term that *fades with distance*::

    behind_o  = behind(y_o) * sig(c (s - s_o + R)),   R = others.behind_range_m, c = others.behind_fade_per_m

(half its weight ``R`` behind the car, ~0 far behind it): the paper's ``behind`` saturates with
distance, which made every car ahead in the lane among the K cost the same however far. The
partner's ``behind`` is the paper's (two-car results unchanged). Predictions do not depend on the
plans, so they carry no gradient. The terminal term is the partner's only. Without a partner (``pair`` off) the car
drives alone: no ``y`` terms, no terminal term.

A terminal table reaches the kernels as four arrays ``(flat, lo, step, shape)``. One table: its
values, lo, step and shape (length 3 or 4). A packed mixture of H tables (``shape[0] == -H``)::

    shape = [-H, dim_0, offset_0, n_0 (dim_0 ints), dim_1, offset_1, n_1, ...]
    lo    = [w_0 .. w_{H-1}, lo_0 (dim_0), lo_1 (dim_1), ...]     (the weights first)
    step  = [step_0 (dim_0), step_1, ...]
    flat  = the tables' C-order values concatenated; table m starts at offset_m

A weight of exactly 0 skips its table (exact: 0 * V = 0 for the finite tables used).

The reward parameters of one car are packed into one float64 vector (:func:`pack_reward`, named
indices ``RP_*``); kernels add each term's value into ``terms`` (indices ``T_*``, names
:data:`TERM_NAMES`) and its gradient into caller buffers. Flags between kernels are passed as
``np.bool_(...)``, not bare constants, so numba compiles one version of the callee, not one per
constant.
"""

from __future__ import annotations

import math
import weakref

import numpy as np
from numba import njit

from ..config.tactical import CarRewardConfig, OthersConfig
from ..road import Road
from ..types import D, HEADING, S, SPEED

from ..strategic.interp import interp_value_grad

TERM_NAMES: tuple[str, ...] = ("lane", "edge", "speed", "other_car", "behind", "control", "terminal")
T_LANE, T_EDGE, T_SPEED, T_OTHER, T_BEHIND, T_CONTROL, T_TERMINAL = range(7)
N_TERMS = 7

(RP_W_LANE, RP_W_EDGE, RP_W_SPEED, RP_W_OTHER, RP_W_BEHIND, RP_W_CONTROL, RP_W_TERMINAL,
 RP_LANE_SIGMA, RP_EDGE_LO, RP_EDGE_HI, RP_EDGE_K, RP_V_GOAL, RP_OTHER_SL, RP_OTHER_SW,
 RP_BEHIND_SLOPE, RP_BEHIND_HW, RP_STEER_REF, RP_ACCEL_REF, RP_LAT_OFFSET_3D, RP_OTHERS_BEHIND_RANGE,
 RP_OTHERS_BEHIND_FADE, RP_LAT_SIGN_3D, RP_LAT_OFFSET_4D, RP_ACCEL_HOLD) = range(24)
N_RP = 24


def pack_reward(cfg: CarRewardConfig, road: Road, others: OthersConfig | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One car's reward parameters for the kernels: ``(rp (N_RP,), lane_centres (n,), lane_gains (n,))``.

    Lane geometry comes from ``road``; shapes given in lane widths use the mean lane width;
    ``others`` the fade of the others' ``behind`` term (default :class:`OthersConfig`).
    Raises ``ValueError`` when ``lane_gains`` does not have one entry per lane.
    """
    n = road.max_lanes
    if len(cfg.lane_gains) != n:
        raise ValueError(f"lane_gains: expected {n} entries (one per lane of road '{road.edge_id}'), got {len(cfg.lane_gains)}")
    w = float(np.mean(road.lane_widths_m))
    rp = np.zeros(N_RP)
    rp[RP_W_LANE] = cfg.lane
    rp[RP_W_EDGE] = cfg.edge
    rp[RP_W_SPEED] = cfg.speed_per_mps2
    rp[RP_W_OTHER] = cfg.other_car
    rp[RP_W_BEHIND] = cfg.behind
    rp[RP_W_CONTROL] = cfg.control
    rp[RP_W_TERMINAL] = cfg.terminal_scale
    rp[RP_LANE_SIGMA] = cfg.lane_sigma_lane_widths * w
    rp[RP_EDGE_LO] = road.edge_lo_m
    rp[RP_EDGE_HI] = road.edge_hi_m
    rp[RP_EDGE_K] = math.log(1.0 / cfg.edge_ref_cost - 1.0) / (cfg.edge_ref_lane_widths * w)
    rp[RP_V_GOAL] = cfg.goal_speed_mps
    rp[RP_OTHER_SL] = cfg.other_sigma_long_m
    rp[RP_OTHER_SW] = cfg.other_sigma_lat_m
    rp[RP_BEHIND_SLOPE] = cfg.behind_slope_per_m
    rp[RP_BEHIND_HW] = cfg.behind_halfwidth_lane_widths * w
    rp[RP_STEER_REF] = cfg.control_ref_steer_rad
    rp[RP_ACCEL_REF] = cfg.control_ref_accel_mps2
    oc = others if others is not None else OthersConfig()
    rp[RP_OTHERS_BEHIND_RANGE] = oc.behind_range_m
    rp[RP_OTHERS_BEHIND_FADE] = oc.behind_fade_per_m
    rp[RP_LAT_SIGN_3D] = 1.0
    return rp, np.asarray(road.lane_centers_m, dtype=np.float64), np.asarray(cfg.lane_gains, dtype=np.float64)


@njit(cache=True)
def _sig(z):
    """Logistic 1 / (1 + exp(-z)) without overflow."""
    if z >= 0.0:
        return 1.0 / (1.0 + math.exp(-z))
    e = math.exp(z)
    return e / (1.0 + e)


@njit(cache=True)
def _state_reward(X, Y, k, rp, lane_c, lane_g, lane_e, gX, gY, terms, pair=True):
    """State reward of self at ``X[k]`` with the partner at ``Y[k]`` (rollouts (M+1, nx)); adds
    d/dX[k] into ``gX[k]`` and d/dY[k] into ``gY[k]``, each term's value into ``terms``. Returns
    the sum. ``pair`` False (no partner: the car drives alone) leaves out the other-car and
    behind terms of ``Y``. Rows are indexed, not sliced: per-step array views cost more than the
    maths.

    The lanes: ``lane_c``, ``lane_g`` (R, K) centres [m] and gains, ``lane_e`` (R, 2) the road's
    right and left edge [m], row ``min(k, R - 1)`` at step ``k`` (R = 1: one cross-section for the
    whole horizon; R = M + 1: the lanes at each step's predicted ``s``). Rows with fewer lanes are
    padded with gain 0 (which adds exact zeros)."""
    total = 0.0
    d = X[k, D]
    row = k if k < lane_c.shape[0] else lane_c.shape[0] - 1
    # lane keeping
    w = rp[RP_W_LANE]
    if w != 0.0:
        inv = 1.0 / (rp[RP_LANE_SIGMA] * rp[RP_LANE_SIGMA])
        r = 0.0
        g = 0.0
        for i in range(lane_c.shape[1]):
            e = d - lane_c[row, i]
            val = lane_g[row, i] * math.exp(-0.5 * e * e * inv)
            r += val
            g -= val * e * inv
        terms[0] += w * r
        total += w * r
        gX[k, D] += w * g
    # road edges
    w = rp[RP_W_EDGE]
    if w != 0.0:
        ke = rp[RP_EDGE_K]
        s1 = _sig(ke * (d - lane_e[row, 1]))
        s2 = _sig(ke * (lane_e[row, 0] - d))
        terms[1] += w * (s1 + s2)
        total += w * (s1 + s2)
        gX[k, D] += w * ke * (s1 * (1.0 - s1) - s2 * (1.0 - s2))
    # speed goal
    w = rp[RP_W_SPEED]
    if w != 0.0:
        ev = X[k, SPEED] - rp[RP_V_GOAL]
        terms[2] += w * ev * ev
        total += w * ev * ev
        gX[k, SPEED] += 2.0 * w * ev
    if pair:
        th = Y[k, HEADING]
        total = _pair_reward(X, k, Y[k, S], Y[k, D], math.cos(th), math.sin(th), rp, gX, gY, np.bool_(True), terms, total, 0.0)
    return total


@njit(cache=True)
def _pair_reward(X, k, ys, yd, c, sn, rp, gX, gY, grad_y, terms, total, fade):
    """The other-car and behind terms of self at ``X[k]`` with another car at ``(ys, yd)``
    (s [m], d [m]) whose heading has cosine ``c`` and sine ``sn``; adds d/dX[k] into ``gX[k]`` and, with ``grad_y``, d/dY[k] into
    ``gY[k]``; the terms' values into ``terms``. Returns ``total`` plus the two terms (added in
    this order: the partner's float sum is the one the regression trajectories were recorded with).
    ``fade`` [1/m] > 0: the behind term fades with distance behind the car (module docstring,
    range ``rp[RP_OTHERS_BEHIND_RANGE]``); 0: the paper's term (the partner's)."""
    d = X[k, D]
    # the other car: Gaussian in the other car's body frame
    w = rp[RP_W_OTHER]
    ds = X[k, S] - ys
    dd = d - yd
    if w != 0.0:
        l = c * ds + sn * dd
        q = -sn * ds + c * dd
        il = 1.0 / (rp[RP_OTHER_SL] * rp[RP_OTHER_SL])
        iq = 1.0 / (rp[RP_OTHER_SW] * rp[RP_OTHER_SW])
        G = math.exp(-0.5 * (l * l * il + q * q * iq))
        terms[3] += w * G
        total += w * G
        dl = -w * G * l * il
        dq = -w * G * q * iq
        g_ds = dl * c - dq * sn
        g_dd = dl * sn + dq * c
        gX[k, S] += g_ds
        gX[k, D] += g_dd
        if grad_y:
            gY[k, S] -= g_ds
            gY[k, D] -= g_dd
            gY[k, HEADING] += dl * q - dq * l  # d l/d th = q, d q/d th = -l
    # behind the other car in its lane
    w = rp[RP_W_BEHIND]
    if w != 0.0:
        b = rp[RP_BEHIND_SLOPE]
        h = rp[RP_BEHIND_HW]
        a1 = _sig(b * (dd + h))
        a2 = _sig(-b * (dd - h))
        a3 = _sig(-b * ds)
        if fade > 0.0:
            a4 = _sig(fade * (ds + rp[RP_OTHERS_BEHIND_RANGE]))
            val = w * a1 * a2 * a3 * a4
            g_dd = w * a3 * a4 * b * (a1 * (1.0 - a1) * a2 - a1 * a2 * (1.0 - a2))
            g_ds = w * a1 * a2 * (a3 * fade * a4 * (1.0 - a4) - b * a3 * (1.0 - a3) * a4)
        else:
            val = w * a1 * a2 * a3
            g_dd = w * a3 * b * (a1 * (1.0 - a1) * a2 - a1 * a2 * (1.0 - a2))
            g_ds = -w * a1 * a2 * b * a3 * (1.0 - a3)
        terms[4] += val
        total += val
        gX[k, S] += g_ds
        gX[k, D] += g_dd
        if grad_y:
            gY[k, S] -= g_ds
            gY[k, D] -= g_dd
    return total


@njit(cache=True)
def _others_reward(X, k, others, n_others, rp, gX, terms):
    """The other-car and behind terms of self at ``X[k]`` with each of the first ``n_others``
    predicted cars ``others[o, k]`` (``others`` (K, M+1, 6) rows ``[s, d, heading, speed,
    cos(heading), sin(heading)]``, the last two precomputed once per replan), their behind terms
    fading with distance (``rp[RP_OTHERS_BEHIND_FADE]``). The predictions do not depend on the
    plans, so only d/dX[k] is added (into ``gX[k]``)."""
    total = 0.0
    fade = rp[RP_OTHERS_BEHIND_FADE]
    for o in range(n_others):
        total = _pair_reward(X, k, others[o, k, S], others[o, k, D], others[o, k, 4], others[o, k, 5], rp, gX, gX,
                             np.bool_(False), terms, total, fade)
    return total


@njit(cache=True)
def _control_reward(U, k, rp, gU, terms):
    """Control-effort reward of step ``k`` of plan U (M, 2); adds d/dU[k] into ``gU[k]``. The
    acceleration counts from ``rp[RP_ACCEL_HOLD]`` [m/s^2] (0, or the acceleration that holds
    the car's speed against drag, ``control_holds_speed``)."""
    w = rp[RP_W_CONTROL]
    if w == 0.0:
        return 0.0
    i0 = 1.0 / rp[RP_STEER_REF]
    i1 = 1.0 / rp[RP_ACCEL_REF]
    a = U[k, 0] * i0
    b = (U[k, 1] - rp[RP_ACCEL_HOLD]) * i1
    val = w * (a * a + b * b)
    terms[5] += val
    gU[k, 0] += 2.0 * w * a * i0
    gU[k, 1] += 2.0 * w * b * i1
    return val


@njit(cache=True)
def _mixture_terminal_reward(XL, XF, k, scale, tv_flat, tv_lo, tv_step, tv_shape, gL, gF, terms,
                             off3=0.0, sgn3=1.0, off4=0.0):
    """``scale * sum_m w_m V_m(g_m(XL[k], XF[k]))`` of a packed mixture (module docstring); adds
    gradients into gL[k], gF[k]; each table mapped by its own dimension's map, as in
    :func:`_terminal_reward`."""
    H = -tv_shape[0]
    g = np.empty(4)
    gg = np.empty(4)
    p = 1  # cursor in tv_shape
    q = H  # cursor in tv_lo (after the weights)
    r = 0  # cursor in tv_step
    total = 0.0
    for h in range(H):
        dim = tv_shape[p]
        start = tv_shape[p + 1]
        size = 1
        for i in range(dim):
            size *= tv_shape[p + 2 + i]
        w = tv_lo[h]
        if w != 0.0:
            if dim == 3:
                off, sgn = off3, sgn3
            else:
                off, sgn = off4, 1.0
            g[0] = XL[k, S] - XF[k, S]
            g[1] = sgn * (XL[k, D] - off)
            if dim == 4:
                g[2] = sgn * (XF[k, D] - off)
            g[dim - 1] = XL[k, SPEED] - XF[k, SPEED]
            ws = scale * w
            val = interp_value_grad(tv_flat[start:start + size], tv_lo[q:q + dim], tv_step[r:r + dim],
                                    tv_shape[p + 2:p + 2 + dim], g[:dim], gg[:dim])
            total += ws * val
            gL[k, S] += ws * gg[0]
            gF[k, S] -= ws * gg[0]
            gL[k, D] += ws * gg[1] * sgn
            if dim == 4:
                gF[k, D] += ws * gg[2] * sgn
            gL[k, SPEED] += ws * gg[dim - 1]
            gF[k, SPEED] -= ws * gg[dim - 1]
        p += 2 + dim
        q += dim
        r += dim
    terms[6] += total
    return total


@njit(cache=True)
def _terminal_reward(XL, XF, k, scale, tv_flat, tv_lo, tv_step, tv_shape, gL, gF, terms,
                     off3=0.0, sgn3=1.0, off4=0.0):
    """``scale * V(g(XL[k], XF[k]))`` (module docstring); adds gradients into gL[k], gF[k].
    Road ``d`` is mapped onto the table's lateral axes by ``d_table = sgn (d - off)``: for a 3D
    table ``off3`` [m] and ``sgn3`` (+1, or -1 to mirror it: its right lane is then the lane on
    the human's left), for a 4D table ``off4`` [m] and +1 -- the lanes the game is played on,
    :func:`hgtp_sumo.tactical.planner.table_map`; ``(0, +1)`` when the road's lane 0 is the
    table's right lane. A mixture maps each of its tables by its own dimension."""
    if tv_shape[0] < 0:
        return _mixture_terminal_reward(XL, XF, k, scale, tv_flat, tv_lo, tv_step, tv_shape, gL, gF, terms,
                                        off3, sgn3, off4)
    dim = tv_shape.shape[0]
    if dim == 3:
        off, sgn = off3, sgn3
    else:
        off, sgn = off4, 1.0
    g = np.empty(dim)
    gg = np.empty(dim)
    g[0] = XL[k, S] - XF[k, S]
    g[1] = sgn * (XL[k, D] - off)
    if dim == 4:
        g[2] = sgn * (XF[k, D] - off)
    g[dim - 1] = XL[k, SPEED] - XF[k, SPEED]
    val = scale * interp_value_grad(tv_flat, tv_lo, tv_step, tv_shape, g, gg)
    terms[6] += val
    gL[k, S] += scale * gg[0]
    gF[k, S] -= scale * gg[0]
    gL[k, D] += scale * gg[1] * sgn
    if dim == 4:
        gF[k, D] += scale * gg[2] * sgn
    gL[k, SPEED] += scale * gg[dim - 1]
    gF[k, SPEED] -= scale * gg[dim - 1]
    return val


#: The speed [m/s] below which the route look-ahead (``route_lookahead_s``) no longer shrinks: a
#: car slowed in a lane that leads off its route to merge behind still sees that lane end.
ROUTE_LOOKAHEAD_MIN_SPEED_MPS = 10.0


def route_lookahead_m(speed_mps: float, lookahead_s: float) -> float:
    """The route look-ahead [m] per lane change of a car at ``speed_mps``: ``lookahead_s`` of
    travel, at no less than :data:`ROUTE_LOOKAHEAD_MIN_SPEED_MPS` (0 when ``lookahead_s`` is 0)."""
    return max(speed_mps, ROUTE_LOOKAHEAD_MIN_SPEED_MPS) * lookahead_s


def lanes_for_car(road: Road, cfg: CarRewardConfig, s_m: float, speed_mps: float,
                  d_m: float = math.nan, horizon_s: float = 0.0) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The lane terms' geometry for a car at ``s_m``: ``(centres (n,), gains (n,), edge_lo, edge_hi)``.

    The lanes present at ``s_m`` (right to left) with the road edges there. Gains: ``lane_gains``
    has one entry per lane of the road's widest cross-section (right first); where fewer lanes are
    present the leftmost entries apply (lanes are added and dropped on the right). A lane that is
    gone ``lane_end_lookahead_s`` of travel ahead (a lane that ends), or that stops continuing
    along the route by then though a lane runs on (``Road.route_cut_s``: no connection along the
    route, a lane its vClass may not use), gets gain 0: nothing holds the car in a lane that ends.
    So does a lane that needs ``n >= 2`` lane changes to one that continues farther along the
    route within ``n`` times that look-ahead (``Road.route_urgent``: the lanes left of an exit),
    and a lane that leads off the route (``Road.route_leaving``) within ``n`` times
    ``route_lookahead_s`` of travel (:func:`route_lookahead_m`; the AV knows its route and leaves
    it early). A car on its approach (``d_m`` in an on-ramp's lane beside the
    road, :meth:`Road.lanes_near`) sees that lane alone, with the rightmost gain and its edges as
    the road edges: it stays in the ramp until the ramp joins the road. The ramp lane is taken
    ``horizon_s / 2`` [s] of travel ahead (0 from :func:`lanes_along`, which asks at each step's
    predicted ``s``; a ramp converges on the road).

    Outer lanes (and those next to ones left out) are not offered at all -- the road edge the car
    sees is then the border of the lanes that remain -- when they end within
    ``lane_end_lookahead_s`` (for every car, the one in it too: its edge term pushes it out before
    the dead end), or within ``lane_entry_lookahead_s`` and are not the car's own lane at ``s``
    (:func:`~hgtp_sumo.road.lanes.lane_rule`, clamped: a car beside the road on the right is in
    the rightmost lane), so the car is fenced out of an ending acceleration lane it has left.
    Without ``d_m`` nothing is left out.
    """
    if d_m == d_m and road.approach is not None:
        s_mid = s_m + 0.5 * max(speed_mps, 0.0) * horizon_s
        near = road.lanes_near(s_mid, d_m)
        if near.n_lanes == 1 and near.lane_ids[0] not in road.lanes_at(s_mid).lane_ids:
            return (np.asarray(near.centers_m, dtype=np.float64), np.asarray(cfg.lane_gains[:1], dtype=np.float64),
                    near.edge_lo_m, near.edge_hi_m)
    here = road.lanes_at(s_m)
    v = max(speed_mps, 0.0)
    ahead = road.lanes_at(s_m + v * cfg.lane_end_lookahead_s)
    n = here.n_lanes
    g_all = cfg.lane_gains
    gains = np.empty(n)
    off_route = [False] * n  # the lane stops continuing along the route in time (docstring)
    for k in range(n):
        g = g_all[len(g_all) - n + k] if len(g_all) >= n else g_all[min(k, len(g_all) - 1)]
        c, w = here.centers_m[k], here.widths_m[k]
        continues = any(abs(c - ca) < 0.5 * w for ca in ahead.centers_m)
        off_route[k] = (road.route_cut_s(s_m, k) <= s_m + v * cfg.lane_end_lookahead_s
                        or road.route_urgent(s_m, k, v * cfg.lane_end_lookahead_s)
                        or road.route_leaving(s_m, k, route_lookahead_m(v, cfg.route_lookahead_s)))
        gains[k] = g if continues and not off_route[k] else 0.0
    lo, hi = 0, n  # the lanes offered: here[lo:hi]
    if d_m == d_m and n > 1:
        reach = road.lanes_at(s_m + v * cfg.lane_entry_lookahead_s) if cfg.lane_entry_lookahead_s > 0.0 else here
        mine = here.lane_of(d_m, clamp=True)

        def gone(k: int) -> bool:  # an outer lane not offered (docstring)
            c, w = here.centers_m[k], here.widths_m[k]
            if gains[k] == 0.0 and (off_route[k] or not any(abs(c - ca) < 0.5 * w for ca in ahead.centers_m)):
                return True  # it ends within lane_end_lookahead_s: for every car, its own too
            return k != mine and not any(abs(c - ca) < 0.5 * w for ca in reach.centers_m)

        while hi - lo > 1 and gone(lo):
            lo += 1
        while hi - lo > 1 and gone(hi - 1):
            hi -= 1
    if lo == 0 and hi == n:
        return np.asarray(here.centers_m, dtype=np.float64), gains, here.edge_lo_m, here.edge_hi_m
    return (np.asarray(here.centers_m[lo:hi], dtype=np.float64), gains[lo:hi],
            here.centers_m[lo] - 0.5 * here.widths_m[lo], here.centers_m[hi - 1] + 0.5 * here.widths_m[hi - 1])


#: Lane rows closer than this [m] are one cross-section (:func:`lanes_along`).
_SAME_LANES_M = 0.25
_UNIFORM: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _uniform(road: Road) -> bool:
    """True when every cross-section of ``road`` has the same lanes, centres within
    :data:`_SAME_LANES_M` (no lane added or ending anywhere; cached per lane table)."""
    table = road.lanes
    if table is None:
        return True
    got = _UNIFORM.get(table)
    if got is None:
        got = table.min_lanes == table.max_lanes
        if got:
            C = table.centers[:, : int(table.count[0])]
            got = bool(np.all(np.abs(C - C[0]) <= _SAME_LANES_M))
        _UNIFORM[table] = got
    return got


def lanes_along(road: Road, cfg: CarRewardConfig, s_m: float, speed_mps: float, d_m: float,
                steps: int, dt_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The lane terms' geometry at each step of a plan: :func:`lanes_for_car` at the predicted
    ``s_k = s + v k dt`` (k = 0 .. ``steps``; constant speed, the car's ``d_m`` now), as
    ``(centres (R, K), gains (R, K), edge_lo (R,), edge_hi (R,))``. ``R = 1`` (the first step's)
    when the lanes at the plan's first and last step are the same (almost everywhere: one
    cross-section, as on a road whose lanes do not change), else ``R = steps + 1``; rows with fewer lanes are padded with
    centre 0 and gain 0."""
    v = max(speed_mps, 0.0)
    first = lanes_for_car(road, cfg, s_m, speed_mps, d_m)
    if road.approach is None and _uniform(road):  # the same lanes everywhere (the S-bend, highway3)
        return first[0].reshape(1, -1), first[1].reshape(1, -1), np.array([first[2]]), np.array([first[3]])
    last = lanes_for_car(road, cfg, s_m + v * steps * dt_s, speed_mps, d_m)
    # "the same": the same lanes with the same gains, centres and edges within 25 cm (a layout
    # change moves an edge by a lane width; the lane centres projected onto the smoothed line of
    # the S-bend wander by up to 5.4 cm along s, near its curvature reversal, which is no change);
    # exactly (1 um) on a road with approaches, whose ramp lanes converge on the road
    # (compared as Python floats: a handful of lanes, where numpy's per-call cost dominates; NaN
    # never compares equal or within tol, as with np.array_equal and np.max)
    tol = _SAME_LANES_M if road.approach is None else 1e-6
    if (first[0].shape == last[0].shape and first[1].tolist() == last[1].tolist()
            and all(abs(a - b) <= tol for a, b in zip(first[0].tolist(), last[0].tolist()))
            and abs(first[2] - last[2]) <= tol and abs(first[3] - last[3]) <= tol):
        return first[0].reshape(1, -1), first[1].reshape(1, -1), np.array([first[2]]), np.array([first[3]])
    rows = [first] + [lanes_for_car(road, cfg, s_m + v * k * dt_s, speed_mps, d_m) for k in range(1, steps)] + [last]
    K = max(r[0].shape[0] for r in rows)
    C = np.zeros((len(rows), K))
    G = np.zeros((len(rows), K))
    for i, r in enumerate(rows):
        C[i, : r[0].shape[0]] = r[0]
        G[i, : r[1].shape[0]] = r[1]
    return C, G, np.array([r[2] for r in rows]), np.array([r[3] for r in rows])


def strategic_state(xL: np.ndarray, xF: np.ndarray, dim: int) -> np.ndarray:
    """Strategic state of two car states: 3D ``[s_L - s_F, d_L, v_L - v_F]``, 4D adds ``d_F``."""
    if dim == 3:
        return np.array([xL[S] - xF[S], xL[D], xL[SPEED] - xF[SPEED]])
    if dim == 4:
        return np.array([xL[S] - xF[S], xL[D], xF[D], xL[SPEED] - xF[SPEED]])
    raise ValueError(f"dim: expected 3 or 4, got {dim!r}")
