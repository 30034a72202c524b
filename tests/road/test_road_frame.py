"""The road frame along a route on the shipped nets (real nets, sumolib; no SUMO run here)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from hgtp_sumo.road import NetError, build_reference_line, load_road
from hgtp_sumo.road.frame import MAX_CURVATURE_PER_M, MAX_DEVIATION_M

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"
ROUTES = {
    "curved2": "s0 c1a c1b c1c c1d c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d s4".split(),
    "highway3": ["h3a", "h3b"],
    "onramp": ["in", "merge", "out"],
}


@pytest.fixture(scope="module", params=sorted(ROUTES))
def route_road(request):
    return load_road(NETS / f"{request.param}.net.xml", route=ROUTES[request.param])


def test_round_trip_within_1cm_everywhere_including_junctions(route_road):
    rng = np.random.default_rng(3)
    s = np.linspace(0.0, route_road.length_m, 4001)  # every 0.5 m: junctions included
    d = rng.uniform(-6.0, 8.0, s.shape)
    x, y = route_road.to_xy(s, d)
    s2, d2 = route_road.to_frame(x, y, s + rng.uniform(-5.0, 5.0, s.shape))
    x2, y2 = route_road.to_xy(s2, d2)
    assert np.max(np.hypot(x2 - x, y2 - y)) < 0.01
    assert np.max(np.abs(s2 - s)) < 0.01 and np.max(np.abs(d2 - d)) < 0.01


def test_s_continuous_and_increasing_along_every_lane_of_the_route(route_road):
    # every lane centre line of every route edge, projected point by point, gives increasing s,
    # and consecutive edges' lanes join without a gap in s (junction lanes fill it)
    for k, edge in enumerate(route_road.edges):
        ids = [lid for lid in route_road.lane_shapes if lid.rsplit("_", 1)[0] == edge]
        for lid in ids:
            shape = route_road.lane_shapes[lid]
            seg = np.hypot(*np.diff(shape, axis=0).T)
            cum = np.concatenate([[0.0], np.cumsum(seg)])
            t = np.linspace(0.0, cum[-1], int(cum[-1]) + 2)
            px, py = np.interp(t, cum, shape[:, 0]), np.interp(t, cum, shape[:, 1])
            s, _ = route_road.to_frame(px, py)
            assert np.all(np.diff(s) > 0), lid
    lo, hi = route_road.lanes.edges_lo_hi()
    assert route_road.lanes.min_lanes >= 2
    assert np.all(hi - lo > 7.0)


def test_heading_and_curvature_continuous_on_the_s_bend():
    road = load_road(NETS / "curved2.net.xml", route=ROUTES["curved2"])
    s = np.linspace(0.0, road.length_m, 20001)
    k = road.curvature_at(s)
    h = road.heading_at(s)
    assert np.max(np.abs(np.diff(k))) < 1e-4  # no jumps: a ramp over metres (0.1 m steps; 1/R = 3.3e-3)
    assert np.max(np.abs(np.diff(h))) < 1e-3
    # the arcs have radius 300 m: left, right, left
    assert k[np.searchsorted(s, 250.0)] == pytest.approx(1 / 300, rel=0.05)
    assert k[np.searchsorted(s, 570.0)] == pytest.approx(-1 / 300, rel=0.05)
    assert k[np.searchsorted(s, 880.0)] == pytest.approx(1 / 300, rel=0.05)
    assert abs(k[np.searchsorted(s, 1500.0)]) < 1e-6
    # lane centres are parallel to the reference line within 2 cm
    for si in range(0, int(road.length_m), 25):
        c = road.lanes_at(si).centers_m
        assert c[0] == pytest.approx(0.0, abs=0.02) and c[1] == pytest.approx(3.7, abs=0.02)


def test_on_ramp_lanes_as_functions_of_s():
    road = load_road(NETS / "onramp.net.xml", route=ROUTES["onramp"])
    before, merge, after = road.lanes_at(300.0), road.lanes_at(750.0), road.lanes_at(1200.0)
    assert before.lane_ids == ("in_0", "in_1") and after.lane_ids == ("out_0", "out_1")
    assert merge.lane_ids == ("merge_0", "merge_1", "merge_2")  # lane 0 = the lane that ends
    assert merge.centers_m == pytest.approx((-3.7, 0.0, 3.7), abs=1e-6)
    assert before.centers_m == pytest.approx((0.0, 3.7), abs=1e-6)
    assert merge.lane_of(-3.0) == 0 and merge.lane_of(0.5) == 1 and before.lane_of(0.5) == 0
    assert road.sumo_lane(750.0, -3.7) == ("merge", 0, "merge_0")
    assert (road.min_lanes, road.max_lanes) == (2, 3)
    # the acceleration lane ends where the next edge starts (within the junction's length)
    s_end = max(i * road.lanes.ds_m for i in range(road.lanes.n_nodes) if "merge_0" in
                [road.lanes.lane_ids[r] for r in road.lanes.lane_ref[i, : road.lanes.count[i]]])
    assert 895.0 < s_end < 905.0
    assert s_end < road.edge_starts_m[2] < s_end + 10.0  # the junction in between


def test_from_to_edges_give_the_shortest_path():
    road = load_road(NETS / "onramp.net.xml", from_edge="in", to_edge="out")
    assert road.edges == ("in", "merge", "out")
    # ramp -> merge -> out: the ramp's lane feeds the acceleration lane, which ends; SUMO drives
    # the route by a lane change on 'merge', and so does the reference line (it crosses from
    # merge_0 to merge_1 along that edge)
    ramp = load_road(NETS / "onramp.net.xml", from_edge="ramp", to_edge="out")
    assert ramp.edges == ("ramp", "merge", "out")
    assert ramp.route_lanes.changes == ((1,), (1, 0, 0), (0, 0))
    s_merge, s_out = ramp.edge_starts_m[1], ramp.edge_starts_m[2]
    early, late = ramp.lanes_at(s_merge + 5.0), ramp.lanes_at(s_out - 15.0)
    assert early.lane_ids == late.lane_ids == ("merge_0", "merge_1", "merge_2")
    assert early.centers_m[0] == pytest.approx(0.0, abs=0.3)  # on the acceleration lane
    assert late.centers_m[1] == pytest.approx(0.0, abs=0.3)  # on the through lane it continues in
    assert ramp.lanes_at(s_out + 50.0).centers_m == pytest.approx((0.0, 3.7), abs=1e-3)


@pytest.mark.parametrize("kwargs, key, msg", [
    ({"route": ["in", "nope"]}, "route", "route edge 'nope' not in net"),
    ({"route": ["in", "out"]}, "route", "are not connected"),
    ({"from_edge": "out", "to_edge": "in"}, "to_edge", "no route from edge 'out' to edge 'in'"),
    ({"from_edge": "in"}, "to_edge", "give both"),
])
def test_bad_routes_name_the_problem(kwargs, key, msg):
    with pytest.raises(NetError, match=msg) as ei:
        load_road(NETS / "onramp.net.xml", **kwargs)
    assert ei.value.key == key


def test_an_old_curved2_route_is_told_the_edges_that_replaced_its_arcs():
    # curved2's arcs c1, c2, c3 were cut into ~50 m edges: a scenario written for the old net
    # names edges the net no longer has, and the message lists what to write instead
    with pytest.raises(NetError, match=r"route edge 'c1' not in net \(the net has c1a, c1b, c1c, c1d;") as ei:
        load_road(NETS / "curved2.net.xml", route=["s0", "c1", "c2", "c3", "s4"])
    assert ei.value.key == "route"
    with pytest.raises(NetError, match=r"edge 'c9' not in net( \(the net has .*\))?$"):
        load_road(NETS / "curved2.net.xml", from_edge="c9", to_edge="s4")


def test_straight_net_keeps_the_exact_affine_frame():
    road = load_road(NETS / "highway2.net.xml")
    assert road.is_straight and road.lane_centers_m == (0.0, 3.7) and road.length_m == 2000.0
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 2000, 50), rng.uniform(-5, 5, 50)
    s, d = road.to_frame(x, y)
    (ox, oy), (tx, ty) = road.origin_xy, road.direction_xy
    for i in range(50):  # bit for bit the formulas of the single-edge road
        dx, dy = float(x[i]) - ox, float(y[i]) - oy
        assert (s[i], d[i]) == (dx * tx + dy * ty, -dx * ty + dy * tx)
        assert road.to_road(float(x[i]), float(y[i])) == (s[i], d[i])


def test_projection_is_local_near_the_hint_on_a_hairpin():
    # a hairpin of radius 15 m: a point between the two branches is nearest to the other
    # branch; searched near the hint it stays on the hint's branch
    th = np.linspace(-math.pi / 2, math.pi / 2, 200)
    pts = np.concatenate([np.column_stack([np.linspace(-200, 0, 201), np.full(201, -15.0)]),
                          np.column_stack([15 * np.cos(th), 15 * np.sin(th)])[1:],
                          np.column_stack([np.linspace(0, -200, 201), np.full(201, 15.0)])[1:]])
    line = build_reference_line(pts, smooth_m=2.0)
    s_a, d_a, _ = line.frame1(-150.0, 4.0, 50.0)      # first branch, 19 m to its left
    s_b, d_b, _ = line.frame1(-150.0, 4.0, line.length_m - 50.0)
    assert s_a == pytest.approx(50.0, abs=0.5) and d_a == pytest.approx(19.0, abs=0.2)
    assert s_b == pytest.approx(line.length_m - 50.0, abs=0.5) and d_b == pytest.approx(11.0, abs=0.2)


def _corner(turn_deg: float, leg_m: float = 60.0) -> np.ndarray:
    """Two straight legs meeting at a corner that turns left by ``turn_deg`` (a ramp junction of a
    real net: straight edges joined by an internal lane of a metre or two)."""
    th = math.radians(turn_deg)
    a = np.column_stack([np.linspace(-leg_m, 0.0, 61), np.zeros(61)])
    b = np.column_stack([np.linspace(0.0, leg_m, 61) * math.cos(th), np.linspace(0.0, leg_m, 61) * math.sin(th)])
    return np.concatenate([a, b[1:]])


def test_the_reference_line_keeps_close_to_a_sharp_junction_corner():
    pts = _corner(30.0)
    dense = np.concatenate([np.linspace(pts[i], pts[i + 1], 11)[:-1] for i in range(len(pts) - 1)] + [pts[-1:]])
    plain = build_reference_line(pts, max_dev_m=math.inf)
    line = build_reference_line(pts)
    _, d_plain = plain.to_frame(dense[:, 0], dense[:, 1])
    _, d = line.to_frame(dense[:, 0], dense[:, 1])
    # the smoothing spline alone cuts the corner by most of the 0.7 m a 1.8 m car has in a 3.2 m lane
    assert np.abs(d_plain).max() > 0.6
    assert np.abs(d).max() <= MAX_DEVIATION_M + 0.01
    # it turns the whole corner, not much sharper than the arc tangent to both legs that passes the
    # corner at the bound (radius 7.1 m: the least curvature a line within the bound can have there)
    assert line.theta[-1] - line.theta[0] == pytest.approx(math.radians(30.0), abs=1e-3)
    r_arc = MAX_DEVIATION_M / (1.0 / math.cos(math.radians(15.0)) - 1.0)
    assert np.abs(line.kappa).max() < 1.5 / r_arc


def test_a_line_already_within_the_bound_is_the_plain_fit():
    th = np.linspace(0.0, 0.5, 151)  # a 300 m radius arc, as the S-bend's
    pts = np.column_stack([300.0 * np.sin(th), 300.0 * (1.0 - np.cos(th))])
    a, b = build_reference_line(pts), build_reference_line(pts, max_dev_m=math.inf)
    for name in ("x", "y", "theta", "kappa"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_the_lanes_of_a_ramp_route_stay_on_its_frame_through_the_junction_corners():
    # SUMO's own ramp example: the off-ramp leaves the motorway and turns by 29 degrees at a junction
    # whose internal lane is 0.84 m long, then by 44 degrees onto the exit; one lane all the way
    import sumo

    net = Path(sumo.SUMO_HOME) / "tools" / "game" / "ramp" / "ramp.net.xml"
    road = load_road(net, route="gneE2 offramp gneE4 gneE16 gneE18 gneE9".split())
    ramp = [i for i in range(road.lanes.n_nodes) if road.lanes.count[i] == 1]
    ids = {road.lanes.lane_ids[road.lanes.lane_ref[i, 0]] for i in ramp}
    assert {":gneJ5_0_0", ":gneJ6_0_0", "gneE16_0"} <= ids
    # the lane's centre never leaves the frame by more than the bound (a car on the frame is on SUMO's lane)
    assert np.abs(road.lanes.centers[ramp, 0]).max() <= MAX_DEVIATION_M + 0.05


def test_a_corner_cut_toward_a_lane_beside_the_chain_is_left_to_the_spline():
    # the corner turns left; a second lane on the left of both legs takes the cut: no lane is left
    pts = _corner(30.0)
    th = math.radians(30.0)

    def on_road(q):  # the chain's lane and one 3.2 m lane to its left, on both legs
        q = np.asarray(q)
        first = (q[:, 0] <= 0.0) & (q[:, 1] >= -1.6) & (q[:, 1] <= 4.8)
        along = q[:, 0] * math.cos(th) + q[:, 1] * math.sin(th)
        side = -q[:, 0] * math.sin(th) + q[:, 1] * math.cos(th)
        return first | ((along >= 0.0) & (side >= -1.6) & (side <= 4.8))

    a = build_reference_line(pts, on_road=on_road)
    b = build_reference_line(pts, max_dev_m=math.inf)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.kappa, b.kappa)


def test_a_lane_chain_jogging_by_a_lane_is_not_followed_tighter_than_a_turning_circle():
    # a one-lane edge, a 4 m junction lane at 50 degrees, then the next edge's rightmost lane
    # 3 m to the right (as OSM imports have): the line turns no sharper than the cap
    a = np.column_stack([np.linspace(-80.0, 0.0, 81), np.zeros(81)])
    b = np.column_stack([np.linspace(2.5, 82.5, 81), np.full(81, -3.0)])
    line = build_reference_line(np.concatenate([a, b]))
    assert np.abs(line.kappa).max() <= 1.1 * MAX_CURVATURE_PER_M
