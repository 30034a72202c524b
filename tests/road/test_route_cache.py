"""Route roads are built once per process and net content (road/net.py's cache)."""

from __future__ import annotations

import shutil
from pathlib import Path

from hgtp_sumo.road import load_road

NETS = Path(__file__).resolve().parents[2] / "sumo_nets"


def test_same_net_and_route_give_the_same_road_and_an_edited_net_is_read_again(tmp_path):
    net = tmp_path / "onramp.net.xml"
    shutil.copy(NETS / "onramp.net.xml", net)
    a = load_road(net, route=["in", "merge", "out"])
    assert load_road(net, route=["in", "merge", "out"]) is a
    assert load_road(net, from_edge="in", to_edge="out") is not a  # another request, its own entry
    # the same bytes elsewhere share nothing by path; new content is a new road
    text = net.read_text().replace('speed="50.00"', 'speed="40.00"')
    assert text != net.read_text()
    net.write_text(text)
    b = load_road(net, route=["in", "merge", "out"])
    assert b is not a and b.speed_limits_mps[0] == 40.0 and a.speed_limits_mps[0] == 50.0
