"""The partner rule (scene/partner.py) and the scene's K nearest others, on hand-made observations."""

import math

import pytest

from hgtp_sumo.config.drivers import DEFAULT_PARTNER_WINDOW_M, PartnerConfig
from hgtp_sumo.config.tactical import OthersConfig
from hgtp_sumo.scene.model import build_scene
from hgtp_sumo.scene.partner import PartnerSelector
from hgtp_sumo.types import Observation, VehicleState

LANE0, LANE1 = 0.0, 3.7


def _obs(t, cars, ego=(500.0, LANE0)):
    veh = {"ego": VehicleState(ego[0], ego[1], 0.0, 30.0, 4.5, 1.8)}
    for vid, (s, d) in cars.items():
        veh[vid] = VehicleState(s, d, 0.0, 28.0, 4.5, 1.8)
    return Observation(t, int(round(t / 0.1)), 0.1, "ego", veh)


def _selector(road, **kw):
    return PartnerSelector(PartnerConfig(**kw).with_window(*DEFAULT_PARTNER_WINDOW_M), road)


def test_nearest_ahead_in_the_ego_lane_is_preferred_to_a_nearer_car_in_the_target_lane(road):
    sel = _selector(road)
    # 'beside' is nearer (3 m) but in the other lane; 'ahead' is 30 m ahead in the ego's lane
    obs = _obs(0.0, {"ahead": (530.0, LANE0), "beside": (503.0, LANE1), "behind": (480.0, LANE0)})
    assert sel.choose(obs, "ego") == "ahead"


def test_without_a_car_ahead_in_its_lane_the_nearest_in_the_target_lane(road):
    sel = _selector(road)
    obs = _obs(0.0, {"a": (520.0, LANE1), "b": (490.0, LANE1), "c": (470.0, LANE0)})
    assert sel.choose(obs, "ego") == "b"  # |x_rel| 10 < 20 (a) < 30 (c, behind in the ego's lane)


def test_no_car_inside_the_window_means_no_partner(road):
    sel = _selector(road)
    hi = DEFAULT_PARTNER_WINDOW_M[1]
    obs = _obs(0.0, {"far_ahead": (500.0 - DEFAULT_PARTNER_WINDOW_M[0] + 1.0, LANE0), "far_behind": (500.0 - hi - 1.0, LANE1)})
    assert sel.choose(obs, "ego") is None
    assert sel.choose(_obs(0.1, {}), "ego") is None  # nobody at all


def test_the_partner_is_kept_in_the_release_band_and_dropped_beyond_it(road):
    sel = _selector(road, release_margin_m=10.0)
    lo = DEFAULT_PARTNER_WINDOW_M[0]  # x_rel = s_ego - s_car >= lo: the car at most -lo ahead
    assert sel.choose(_obs(0.0, {"h": (530.0, LANE1)}), "ego") == "h"
    # 5 m beyond the window: no longer a candidate, but kept (hysteresis)
    assert sel.choose(_obs(0.1, {"h": (500.0 - lo + 5.0, LANE1)}), "ego") == "h"
    # 11 m beyond: released, and nobody else is in the window -> alone
    assert sel.choose(_obs(0.2, {"h": (500.0 - lo + 11.0, LANE1)}), "ego") is None
    # a released car is a candidate again only inside the window itself
    assert sel.choose(_obs(0.3, {"h": (500.0 - lo + 5.0, LANE1)}), "ego") is None
    assert sel.choose(_obs(0.4, {"h": (500.0 - lo - 1.0, LANE1)}), "ego") == "h"


def test_a_challenger_takes_over_only_when_clearly_nearer_for_the_hold_time(road):
    sel = _selector(road, switch_margin_m=5.0, switch_hold_s=0.5)
    assert sel.choose(_obs(0.0, {"a": (520.0, LANE1)}), "ego") == "a"
    # 'b' 3 m nearer than 'a' (same class): inside the margin, never a switch
    for k in range(1, 10):
        assert sel.choose(_obs(0.1 * k, {"a": (520.0, LANE1), "b": (483.0, LANE1)}), "ego") == "a"
    # 'b' 12 m nearer: a switch after 0.5 s of being the better one at every replan, not before
    t0 = 1.0
    seen = [sel.choose(_obs(t0 + 0.1 * k, {"a": (520.0, LANE1), "b": (492.0, LANE1)}), "ego") for k in range(8)]
    assert seen[:5] == ["a"] * 5 and seen[5:] == ["b"] * 3
    # an interruption restarts the hold: 'a' and 'b' alternate being nearer -> no flip-flopping
    sel2 = _selector(road, switch_margin_m=5.0, switch_hold_s=0.5)
    sel2.choose(_obs(0.0, {"a": (520.0, LANE1)}), "ego")
    flips = []
    for k in range(1, 30):
        near_b = (k // 3) % 2 == 0  # 'b' is clearly nearer for 0.3 s, then not, ...
        cars = {"a": (520.0, LANE1), "b": (492.0 if near_b else 530.0, LANE1)}
        flips.append(sel2.choose(_obs(0.1 * k, cars), "ego"))
    assert set(flips) == {"a"}


def test_a_better_class_wins_after_the_hold_even_if_farther(road):
    sel = _selector(road, switch_hold_s=0.2)
    assert sel.choose(_obs(0.0, {"side": (505.0, LANE1)}), "ego") == "side"
    cars = {"side": (505.0, LANE1), "lead": (540.0, LANE0)}  # a car ahead in the ego's lane appears
    assert [sel.choose(_obs(0.1 + 0.1 * k, cars), "ego") for k in range(4)] == ["side", "side", "lead", "lead"]


def test_a_lost_partner_is_replaced_at_once(road):
    sel = _selector(road, switch_hold_s=5.0)
    assert sel.choose(_obs(0.0, {"a": (520.0, LANE0), "b": (495.0, LANE1)}), "ego") == "a"
    assert sel.choose(_obs(0.1, {"b": (495.0, LANE1)}), "ego") == "b"  # 'a' left the net


def test_a_pinned_partner_overrides_the_rule(road):
    sel = PartnerSelector(PartnerConfig().with_window(*DEFAULT_PARTNER_WINDOW_M), road, pinned="far")
    obs = _obs(0.0, {"near": (510.0, LANE0), "far": (900.0, LANE1)})
    assert sel.choose(obs, "ego") == "far"
    assert sel.choose(_obs(0.1, {"near": (510.0, LANE0)}), "ego") is None


def test_the_scene_has_the_k_nearest_others_without_the_partner(road):
    cars = {f"c{i}": (500.0 + 7.0 * (i + 1) * (-1) ** i, LANE0 if i % 2 else LANE1) for i in range(12)}
    cars["far"] = (500.0 + 400.0, LANE0)
    obs = _obs(0.0, cars)
    sc = build_scene(obs, "ego", "c0", OthersConfig(max_cars=8, range_m=150.0), 5, 0.1)
    assert sc.partner_id == "c0" and "c0" not in sc.other_ids
    assert sc.other_ids == tuple(f"c{i}" for i in range(1, 9))  # nearest first, the partner excluded
    assert sc.predictions.shape == (8, 6, 4) and sc.others.shape == (8, 4)
    dist = [math.hypot(s - 500.0, d) for s, d in (cars[v] for v in sc.other_ids)]
    assert dist == sorted(dist)
    # a missing partner id -> no partner; max_cars 0 -> the two-car problem
    assert build_scene(obs, "ego", "gone", OthersConfig(max_cars=0), 5, 0.1).partner_id is None
    assert build_scene(obs, "ego", "c0", OthersConfig(max_cars=0), 5, 0.1).n_others == 0


@pytest.mark.parametrize("bad", [[10.0, -10.0], [0.0], [1.0, 2.0, 3.0]])
def test_a_window_must_be_lo_hi(bad):
    with pytest.raises(ValueError, match="lo < hi"):
        PartnerConfig(window_m=bad)


def test_the_window_is_resolved_at_load_from_the_planners_table(make_scenario):
    def window(driver):
        sc = make_scenario({
            "name": "w", "simulation": {"duration_s": 1.0, "seed": 0},
            "ego": {"id": "ego", "start": {"s_m": 100.0, "lane": 0, "speed_mps": 30.0}, "driver": driver},
            "humans": [{"id": "h", "start": {"s_m": 120.0, "lane": 1, "speed_mps": 30.0}, "driver": {"type": "optimizer"}}],
            "success": {"kind": "no_collision"}})
        return tuple(sc.config.ego.driver.partner.window_m)

    w3, w4 = window({"type": "hierarchical_3d"}), window({"type": "hierarchical_4d"})
    assert w3 == pytest.approx((-56.92, 56.92), abs=0.01) and w4 == pytest.approx((-42.69, 42.69), abs=0.01)
    assert window({"type": "tactical"}) == DEFAULT_PARTNER_WINDOW_M
    assert window({"type": "hierarchical_adaptive"}) == pytest.approx(w3)  # the union of 3D and 4D tables
    assert window({"type": "hierarchical_3d", "partner": {"window_m": [-30.0, 20.0]}}) == (-30.0, 20.0)
