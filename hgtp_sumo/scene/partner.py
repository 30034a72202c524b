"""The partner rule: which car the ego plays the tactical game with, chosen at every replan.

Notation: ``x_rel = s_ego - s_car`` (the strategic table's first axis); ``k(d)`` the lane index
of lateral position ``d`` by the one lane rule (:func:`hgtp_sumo.road.lanes.lane_rule`) with the
lanes of the road at the ego's ``s``, *clamped* to the outermost lanes (so a car on an on-ramp
beside the road counts as in the road's outer lane, the lane it merges into). Settings:
:class:`~hgtp_sumo.config.drivers.PartnerConfig` (``window_m = [lo, hi]``, ``adjacent_lanes``,
``release_margin_m``, ``switch_margin_m``, ``switch_hold_s``).

1. **Candidates**: observed cars (finite state) with ``lo <= x_rel <= hi`` and
   ``|k(d_car) - k(d_ego)| <= adjacent_lanes`` -- the ego's lane and the lanes next to it.
2. **Preference**: class 0 -- ahead in the ego's lane (``x_rel < 0``, same lane); class 1 --
   every other candidate (the target lane around the ego, or behind it in its lane). The
   preferred candidate is the one of the lowest class, then the smallest ``|x_rel|`` (then id).
3. **Hysteresis**: the current partner is *kept* while it is observed and within the window
   widened by ``release_margin_m`` on both sides (and laterally by one more lane). A different
   candidate replaces it only if it is better -- a lower class than the partner's now (a partner
   that is no longer a candidate has class 2), or the same class and nearer by more than
   ``switch_margin_m`` -- at every replan for at least ``switch_hold_s`` (the same challenger).
   A partner that is lost (gone, or outside the widened window) is replaced at once by the
   preferred candidate.
4. **No candidate** and no kept partner: no partner -- the ego drives alone (no phantom car):
   the tactical problem then has no pair terms and no strategic terminal value, and the other
   cars still enter through the scene's others.

A partner fixed in the config (the driver's ``human``) overrides the rule: it is the partner
whenever it is observed (else none).
"""

from __future__ import annotations

import math

from ..road.lanes import lane_rule
from ..types import Observation

#: Class of a kept partner that is no longer a candidate (any candidate is preferred to it).
_NOT_A_CANDIDATE = 2


class PartnerSelector:
    """The rule of the module docstring, with its hysteresis state (one per planning car)."""

    def __init__(self, cfg, road, pinned: str | None = None):
        if cfg.window_m is None:
            raise ValueError("partner.window_m: expected [lo, hi] (resolved when the scenario is loaded)")
        self.cfg = cfg
        self.road = road
        self.pinned = pinned
        self.lo, self.hi = float(cfg.window_m[0]), float(cfg.window_m[1])
        # the straight road's lanes are the same at every s: look them up once
        self._lanes = road.lanes_at(0.0) if road.is_straight else None
        self.reset()

    def reset(self) -> None:
        """Forget the partner and any challenger (start of an episode)."""
        self.partner: str | None = None
        self._challenger: str | None = None
        self._since = math.nan

    def _classify(self, obs: Observation, ego_id: str) -> dict[str, tuple[int, float, bool]]:
        """``id -> (class, |x_rel|, kept-ok)`` of every other finite car: class 0/1 for candidates,
        2 otherwise; ``kept-ok`` whether it is inside the widened (release) window."""
        me = obs.vehicles[ego_id]
        lanes = self._lanes if self._lanes is not None else self.road.lanes_at(me.s_m)
        k_ego = lanes.lane_of(me.d_m, clamp=True)
        lat = self.cfg.adjacent_lanes
        lat_keep = lat + 1
        m = self.cfg.release_margin_m
        out: dict[str, tuple[int, float, bool]] = {}
        # LaneSet.lane_of's rule, its arguments taken once for every car
        centres, widths = lanes.centers_m, lanes.widths_m
        n_lanes = len(centres)
        for vid, st in obs.vehicles.items():
            if vid == ego_id or not math.isfinite(st.s_m + st.d_m + st.heading_rad + st.speed_mps):
                continue
            x_rel = me.s_m - st.s_m
            k = lane_rule(st.d_m, centres, widths, n_lanes, True)
            dk = abs(k - k_ego)
            keep = self.lo - m <= x_rel <= self.hi + m and dk <= lat_keep
            if self.lo <= x_rel <= self.hi and dk <= lat:
                cls = 0 if (x_rel < 0.0 and k == k_ego) else 1
            else:
                cls = _NOT_A_CANDIDATE
            out[vid] = (cls, abs(x_rel), keep)
        return out

    def choose(self, obs: Observation, ego_id: str) -> str | None:
        """The partner for this replan (module docstring); updates the hysteresis state."""
        if self.pinned is not None:
            self.partner = self.pinned if self.pinned in obs.vehicles else None
            return self.partner
        info = self._classify(obs, ego_id)
        cands = sorted((c, dist, vid) for vid, (c, dist, _) in info.items() if c < _NOT_A_CANDIDATE)
        cur = self.partner
        if cur is not None and not (cur in info and info[cur][2]):
            cur = None  # lost: gone, or outside the widened window
        if cur is None:
            self.partner = cands[0][2] if cands else None
            self._challenger, self._since = None, math.nan
            return self.partner
        c_cur, dist_cur, _ = info[cur]
        best = next(((c, dist, vid) for c, dist, vid in cands if vid != cur), None)
        better = best is not None and (best[0] < c_cur or (best[0] == c_cur and best[1] + self.cfg.switch_margin_m < dist_cur))
        if not better:
            self._challenger, self._since = None, math.nan
            return cur
        if best[2] != self._challenger:
            self._challenger, self._since = best[2], obs.time_s
        if obs.time_s - self._since >= self.cfg.switch_hold_s - 1e-9:
            self.partner = best[2]
            self._challenger, self._since = None, math.nan
        return self.partner
