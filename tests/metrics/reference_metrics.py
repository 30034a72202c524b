"""The episode metrics computed the direct way, as the reference of the package's computation.

:func:`reference_compute` measures a log with every pair of listed vehicles at every step (numpy
over the steps, a Python loop over the pairs: O(N^2 T)), the ego's clearance with (T, 4, 4, 2)
corner arrays, the lanes vehicle by vehicle, and the traffic collisions by offsets in the
(step, s)-sorted rows (:func:`reference_pair_collisions`). The package computes the same in long
format over the nearby pairs (:mod:`hgtp_sumo.metrics.pairs`); both must agree to 1e-9
(:func:`assert_same`). Pieces that both compute alike (the success predicate, a vehicle's held
lane changes from its lane sequence, kinematics, safety, scene, the traffic metrics but their
collisions) are the package's own, fed with the reference's inputs.
"""

from __future__ import annotations

import dataclasses
import math
from unittest import mock

import numpy as np

from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.geometry import rectangles_overlap
from hgtp_sumo.metrics import episode as ep
from hgtp_sumo.metrics import traffic as traffic_mod
from hgtp_sumo.metrics.episode import Collision, EgoHumanMetrics, EpisodeMetrics, ReplanStats, SumoCollision
from hgtp_sumo.types import D, HEADING, S, SPEED, EpisodeLog

TOLERANCE = 1e-9


def _extents(states, lengths, widths):
    c = np.abs(np.cos(states[..., HEADING]))
    si = np.abs(np.sin(states[..., HEADING]))
    return 0.5 * (lengths * c + widths * si), 0.5 * (lengths * si + widths * c)


def _corners(fp):
    c, si = np.cos(fp[:, 2]), np.sin(fp[:, 2])
    hl, hw = 0.5 * fp[:, 3], 0.5 * fp[:, 4]
    lx = np.stack([hl, hl, -hl, -hl], axis=1)
    ly = np.stack([-hw, hw, hw, -hw], axis=1)
    x = fp[:, 0:1] + lx * c[:, None] - ly * si[:, None]
    y = fp[:, 1:2] + lx * si[:, None] + ly * c[:, None]
    return np.stack([x, y], axis=2)


def _point_to_polygon_edges(p, poly):
    a = poly
    b = np.roll(poly, -1, axis=1)
    ab = (b - a)[:, None, :, :]
    ap = p[:, :, None, :] - a[:, None, :, :]
    denom = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    u = np.clip(np.sum(ap * ab, axis=-1) / denom, 0.0, 1.0)
    diff = ap - u[..., None] * ab
    return np.sqrt(np.min(np.sum(diff * diff, axis=-1), axis=(1, 2)))


def _lane_changes(vid, t, s, d, lanes, grid, hold_s):
    if t.shape[0] < 2:
        return []
    prev_here = grid.lane_index(s[1:], d[:-1])
    cont = lanes - np.concatenate(([0], np.cumsum(prev_here - lanes[:-1])))
    return ep._held_changes(vid, t, s, d, lanes, prev_here, cont, grid, hold_s)


def reference_pair_collisions(rows, time_s):
    """Traffic collisions among all rows by offsets ``m`` in the (step, s)-sorted rows."""
    out: dict[tuple[int, int], list[int]] = {}
    if rows.s.size < 2:
        return out
    hs, hd = traffic_mod._half_extents(rows)
    order = np.lexsort((rows.s, rows.step))
    st, s, d = rows.step[order], rows.s[order], rows.d[order]
    hs_o, hd_o, veh = hs[order], hd[order], rows.veh[order]
    reach = 2.0 * float(hs.max())
    for m in range(1, s.size):
        same = st[m:] == st[:-m]
        ds = s[m:] - s[:-m]
        near = same & (ds <= reach)
        if not near.any():
            break
        cand = near & (ds <= hs_o[m:] + hs_o[:-m]) & (np.abs(d[m:] - d[:-m]) <= hd_o[m:] + hd_o[:-m])
        for a in np.flatnonzero(cand):
            ra, rb = order[a], order[a + m]
            fa = (rows.s[ra], rows.d[ra], rows.psi[ra], rows.length[ra], rows.width[ra])
            fb = (rows.s[rb], rows.d[rb], rows.psi[rb], rows.length[rb], rows.width[rb])
            if rectangles_overlap(np.asarray(fa), np.asarray(fb)):
                i, j = int(veh[a]), int(veh[a + m])
                out.setdefault((i, j) if i < j else (j, i), []).append(int(st[a]))
    return out


def reference_compute(log: EpisodeLog, success: SuccessConfig, *, lane_hold_s: float = 1.0) -> EpisodeMetrics:
    """The metrics of ``log`` computed pair by pair over all steps (module docstring)."""
    n_t, n = ep._validate(log)
    t = np.asarray(log.time_s, dtype=float)
    x = np.asarray(log.states, dtype=float)
    lengths = np.asarray(log.lengths_m, dtype=float)
    widths = np.asarray(log.widths_m, dtype=float)
    ids = tuple(log.vehicle_ids)
    valid = np.asarray(log.present, dtype=bool) & np.all(np.isfinite(x), axis=-1)
    hs, hd = _extents(x, lengths, widths)
    grid = log.lanes()
    lanes = np.where(valid, grid.lane_index(x[..., S], x[..., D]), -1)
    edge_lo, edge_hi = grid.edges(x[..., S])
    vlong = x[..., SPEED] * np.cos(x[..., HEADING])

    collisions: list[Collision] = []
    min_ttc, min_ttc_pair, min_ttc_time = math.inf, None, math.nan
    ego_h: list[EgoHumanMetrics] = []
    lead_of: dict[int, np.ndarray] = {}
    for i in range(n):
        fp_i = np.column_stack([x[:, i, S], x[:, i, D], x[:, i, HEADING], np.full(n_t, lengths[i]), np.full(n_t, widths[i])])
        for j in range(i + 1, n):
            fp_j = np.column_stack([x[:, j, S], x[:, j, D], x[:, j, HEADING], np.full(n_t, lengths[j]),
                                    np.full(n_t, widths[j])])
            both = valid[:, i] & valid[:, j]
            ds = np.where(both, x[:, j, S] - x[:, i, S], np.nan)
            dd = np.where(both, x[:, j, D] - x[:, i, D], np.nan)
            with np.errstate(invalid="ignore"):
                aabb = both & (np.abs(ds) <= hs[:, i] + hs[:, j]) & (np.abs(dd) <= hd[:, i] + hd[:, j])
                lat = both & (np.abs(dd) < hd[:, i] + hd[:, j])
            hit = np.zeros(n_t, dtype=bool)
            for k in np.flatnonzero(aabb):
                hit[k] = rectangles_overlap(fp_i[k], fp_j[k])
            if hit.any():
                k = np.flatnonzero(hit)
                collisions.append(Collision((ids[i], ids[j]), float(t[k[0]]), float(t[k[-1]]), int(k.size)))
            j_leads = ds >= 0
            gap = np.abs(ds) - hs[:, i] - hs[:, j]
            closing = np.where(j_leads, vlong[:, i] - vlong[:, j], vlong[:, j] - vlong[:, i])
            with np.errstate(invalid="ignore", divide="ignore"):
                ttc = np.where(lat & (gap >= 0) & (closing > 0), gap / closing, np.inf)
            ttc = np.where(both, np.where(hit, 0.0, ttc), np.inf)
            kt = int(np.argmin(ttc))
            pair_ttc = float(ttc[kt])
            if pair_ttc < min_ttc:
                min_ttc, min_ttc_pair, min_ttc_time = pair_ttc, (ids[i], ids[j]), float(t[kt])
            if i == 0:
                gap_lat = np.where(lat, gap, np.inf)
                kg = int(np.argmin(gap_lat))
                ci, cj = _corners(fp_i[both]), _corners(fp_j[both])
                clear = np.full(n_t, np.inf)
                if ci.shape[0]:
                    cl = np.minimum(_point_to_polygon_edges(ci, cj), _point_to_polygon_edges(cj, ci))
                    clear[both] = np.where(hit[both], 0.0, cl)
                kc = int(np.argmin(clear))
                lead = np.where(both, (x[:, 0, S] - hs[:, 0]) - (x[:, j, S] + hs[:, j]), np.nan)
                lead_of[j] = lead
                kb = np.flatnonzero(both)
                last = int(kb[-1]) if kb.size else -1
                ego_h.append(EgoHumanMetrics(
                    human_id=ids[j], min_gap_m=float(gap_lat[kg]),
                    min_gap_time_s=float(t[kg]) if math.isfinite(gap_lat[kg]) else math.nan,
                    min_ttc_s=pair_ttc, min_ttc_time_s=float(t[kt]) if math.isfinite(pair_ttc) else math.nan,
                    min_clearance_m=float(clear[kc]),
                    min_clearance_time_s=float(t[kc]) if math.isfinite(clear[kc]) else math.nan,
                    final_rel_s_m=float(ds[last] * -1.0) if last >= 0 else math.nan,
                    final_lead_m=float(lead[last]) if last >= 0 else math.nan,
                ))
    collisions.sort(key=lambda c: (c.first_time_s, c.vehicles))
    min_gap = min((h.min_gap_m for h in ego_h), default=math.inf)

    sumo = tuple(SumoCollision(float(a), str(b), str(c)) for a, b, c in log.sumo_collisions)
    ours_pairs = {frozenset(c.vehicles) for c in collisions}
    sumo_pairs = {frozenset((c.collider, c.victim)) for c in sumo}
    order = {v: k for k, v in enumerate(ids)}

    def _sorted_pairs(pairs):
        out = [tuple(sorted(p, key=lambda v: (order.get(v, n), v))) for p in pairs]
        return tuple(sorted(out, key=lambda p: (order.get(p[0], n), order.get(p[1], n), p)))

    lane_changes, final_lanes, offroad = [], [], []
    for i in range(n):
        v = valid[:, i]
        lane_changes += _lane_changes(ids[i], t[v], x[v, i, S], x[v, i, D], lanes[v, i], grid, lane_hold_s)
        kv = np.flatnonzero(v)
        final_lanes.append(int(lanes[kv[-1], i]) if kv.size else -1)
        with np.errstate(invalid="ignore"):
            off = v & ((x[:, i, D] - hd[:, i] < edge_lo[:, i] - 1e-9) | (x[:, i, D] + hd[:, i] > edge_hi[:, i] + 1e-9))
        if log.approach_grid is not None and off.any():
            off &= ~log.approach_grid.contains(x[:, i, S], x[:, i, D] - hd[:, i], x[:, i, D] + hd[:, i])
        offroad.append(int(off.sum()))
    lane_changes.sort(key=lambda lc: (lc.time_s, order[lc.vehicle_id]))

    ev = valid[:, 0]
    spd = np.where(ev, x[:, 0, SPEED], np.nan)
    acc, jerk = ep._finite_diff(t, x[:, 0, SPEED], ev)
    _, lat_acc = ep._finite_diff(t, x[:, 0, D], ev)
    replan_ms = np.asarray(log.replan_ms, dtype=float)
    fallback = np.asarray(log.fallback, dtype=bool)
    replan = []
    for i in range(n):
        r = replan_ms[:, i]
        r = r[np.isfinite(r)]
        if r.size:
            replan.append(ReplanStats(ids[i], int(r.size), float(np.percentile(r, 50)), float(np.percentile(r, 95)),
                                      float(r.max()), int(fallback[:, i].sum())))
    traffic = None
    if log.traffic is not None:
        ego_lc = [(lc.time_s, lc.to_lane) for lc in lane_changes if lc.vehicle_id == ids[0]]
        with mock.patch.object(traffic_mod, "pair_collisions", reference_pair_collisions):
            traffic = traffic_mod.compute_traffic(
                log, ego_lc, target_distance_m=success.distance_m if success.kind == "distance" else None,
                lane_of=grid.lane_index)
    ok, why, other_id, lane_target, t_succ = ep._success(
        log, success, t, valid, lambda i: lanes[:, i], lambda j: lead_of[j], collisions, ids, grid, x, traffic)
    return EpisodeMetrics(
        scenario_name=log.scenario_name, config_hash=log.config_hash, seed=int(log.seed), status=log.status,
        reason=log.reason, vehicle_ids=ids, n_steps=n_t, duration_s=float(t[-1] - t[0]), success=ok,
        success_kind=success.kind, success_other=other_id, success_lane=lane_target, success_reason=why,
        success_time_s=t_succ, collisions=tuple(collisions), sumo_collisions=sumo,
        sumo_missed_pairs=_sorted_pairs(ours_pairs - sumo_pairs), sumo_only_pairs=_sorted_pairs(sumo_pairs - ours_pairs),
        ego_humans=tuple(ego_h), min_gap_m=float(min_gap), min_ttc_s=float(min_ttc),
        min_ttc_vehicles=min_ttc_pair if math.isfinite(min_ttc) else None,
        min_ttc_time_s=min_ttc_time if math.isfinite(min_ttc) else math.nan,
        lane_changes=tuple(lane_changes), final_lanes=tuple(final_lanes), offroad_steps=tuple(offroad),
        max_speed_mps=float(np.nanmax(spd)) if ev.any() else math.nan,
        min_speed_mps=float(np.nanmin(spd)) if ev.any() else math.nan,
        max_abs_accel_mps2=ep._nanmax_abs(acc), max_abs_jerk_mps3=ep._nanmax_abs(jerk),
        max_abs_lat_accel_mps2=ep._nanmax_abs(lat_acc), replan=tuple(replan), fallback_count=int(fallback.sum()),
        safety=ep.compute_safety(log, collisions), belief=ep.belief_summary(log), traffic=traffic,
        scene=ep.compute_scene(log), trajectory_hash=log.trajectory_hash(),
    )


def assert_same(a, b, path: str = "metrics", tol: float = TOLERANCE) -> None:
    """``a`` and ``b`` (dataclasses, tuples, dicts, numbers, strings) agree: floats to ``tol``
    (absolute, relative above 1; NaN = NaN, inf = inf), everything else exactly."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), f"{path}: {type(a).__name__} != {type(b).__name__}"
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}", tol)
    elif isinstance(a, (tuple, list)):
        assert isinstance(b, (tuple, list)) and len(a) == len(b), f"{path}: {a!r} != {b!r}"
        for k, (p, q) in enumerate(zip(a, b)):
            assert_same(p, q, f"{path}[{k}]", tol)
    elif isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]", tol)
    elif isinstance(a, (float, np.floating)) and not isinstance(a, bool):
        a, b = float(a), float(b)
        if math.isnan(a) or math.isinf(a):
            assert (math.isnan(b) and math.isnan(a)) or a == b, f"{path}: {a} != {b}"
        else:
            assert abs(a - b) <= tol * max(1.0, abs(a)), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"
