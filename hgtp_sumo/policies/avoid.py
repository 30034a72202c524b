"""How model humans avoid the other cars (every vehicle but the ego): one rule, shared.

Settings: :class:`~hgtp_sumo.config.drivers.AvoidConfig` (``a_max``, ``b``, ``T``, ``s0``,
``max_decel``). Road frame, SI. ``gap`` is a bumper gap ``s_lead - s - (L + L_lead) / 2``; a car is
"in the lane at d" when its centre is within half a lane width of ``d``.

- :func:`accel_cap`: IDM's interaction term toward the nearest such car ahead (Treiber et al. 2000)::

      a_cap = a_max [1 - (s* / gap)^2],  s* = s0 + max(0, v T + v (v - v_lead) / (2 sqrt(a_max b)))

  clipped to ``>= -max_decel``; +inf when there is no car ahead (nothing changes: a two-car scene
  with the ego is unaffected).
- :func:`lane_blocked`: another car in the lane at ``d`` with a bumper gap (ahead or behind)
  below ``s0 + T v_rear``, ``v_rear`` the speed of the rear car of the two.

The ego is excluded on purpose: each human model meets the ego through its own model of it (the
game, the prediction, the strategic sample); this adds the cars that model does not see.
"""

from __future__ import annotations

import math

from ..types import Observation


def leader_ahead(obs: Observation, self_id: str, d_m: float, half_lane_m: float) -> tuple[float, float] | None:
    """``(bumper gap [m], speed [m/s])`` of the nearest non-ego vehicle ahead of ``self_id`` in the
    lane at ``d_m``, or None."""
    me = obs.vehicles[self_id]
    best: tuple[float, float] | None = None
    for vid, st in obs.vehicles.items():
        if vid == self_id or vid == obs.ego_id:
            continue
        ds = st.s_m - me.s_m
        if ds > 0.0 and abs(st.d_m - d_m) < half_lane_m:
            gap = ds - 0.5 * (me.length_m + st.length_m)
            if best is None or gap < best[0]:
                best = (gap, st.speed_mps)
    return best


def accel_cap(obs: Observation, self_id: str, d_m: float, half_lane_m: float, cfg) -> float:
    """The most acceleration [m/s^2] ``self_id`` may use for the car ahead in the lane at ``d_m``
    (module docstring); +inf without one or with ``cfg.enabled`` false."""
    if not cfg.enabled:
        return math.inf
    lead = leader_ahead(obs, self_id, d_m, half_lane_m)
    if lead is None:
        return math.inf
    gap, v_lead = lead
    v = obs.vehicles[self_id].speed_mps
    a = cfg.accel_mps2
    s_star = cfg.min_gap_m + max(0.0, v * cfg.time_headway_s + v * (v - v_lead) / (2.0 * math.sqrt(a * cfg.comfort_decel_mps2)))
    cap = a * (1.0 - (s_star / max(gap, 0.1)) ** 2)
    return max(cap, -cfg.max_decel_mps2)


def lane_blocked(obs: Observation, self_id: str, d_m: float, half_lane_m: float, cfg) -> str | None:
    """The id of a non-ego vehicle in the lane at ``d_m`` too close to move in beside (module
    docstring), or None (also with ``cfg.enabled`` false)."""
    if not cfg.enabled:
        return None
    me = obs.vehicles[self_id]
    for vid, st in obs.vehicles.items():
        if vid == self_id or vid == obs.ego_id or abs(st.d_m - d_m) >= half_lane_m:
            continue
        ds = st.s_m - me.s_m
        gap = abs(ds) - 0.5 * (me.length_m + st.length_m)
        v_rear = me.speed_mps if ds >= 0.0 else st.speed_mps
        if gap < cfg.min_gap_m + cfg.time_headway_s * v_rear:
            return vid
    return None
