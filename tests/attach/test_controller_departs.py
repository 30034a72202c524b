"""Every way SUMO lets a vehicle depart (``departPos``, ``departLane``, ``departSpeed``): the
controller takes the ego over where SUMO put it -- read back after it departs, never predicted --
and drives it on (a front bumper at the route's start puts the centre behind the route's first
edge: ``departPos="free"``/``"base"`` with the first lane free)."""

from __future__ import annotations

import pytest

from hgtp_sumo.bench.traffic_cfg import write_traffic_sumocfg

DEPARTS = [
    {"departPos": "free", "departLane": "free", "departSpeed": "max"},
    {"departPos": "free", "departLane": "best", "departSpeed": "0"},
    {"departPos": "base", "departLane": "best", "departSpeed": "desired"},
    {"departPos": "random", "departLane": "random", "departSpeed": "random"},
    {"departPos": "last", "departLane": "first", "departSpeed": "avg"},
    {"departPos": "random_free", "departLane": "allowed", "departSpeed": "speedLimit"},
    {"departPos": "0", "departLane": "0", "departSpeed": "0"},
]


@pytest.mark.parametrize("attrs", DEPARTS, ids=lambda a: "-".join(a.values()))
def test_the_ego_is_taken_over_where_sumo_departed_it(tmp_path, attrs):
    import libsumo

    from hgtp_sumo import Controller

    cfg = write_traffic_sumocfg(tmp_path / "user", vehs_per_hour=600.0, ego_depart_s=1.0, end_s=30.0,
                                ego_route="c3a c3b c3c c3d")
    routes = cfg.with_name("traffic.rou.xml")
    text = routes.read_text()
    new = " ".join(f'{k}="{v}"' for k, v in attrs.items())
    assert 'departLane="1" departSpeed="max"' in text
    routes.write_text(text.replace('departLane="1" departSpeed="max"', new))
    ctl = Controller.from_config({"driver": {"type": "tactical"}}, ego_id="ego")
    libsumo.start(["sumo", "-c", str(cfg), "--no-step-log", "true", "--no-warnings", "true"])
    try:
        active, first_state, done = 0, None, None
        for _ in range(400):
            if first_state is None and "ego" in libsumo.vehicle.getIDList():
                pos0 = libsumo.vehicle.getLanePosition("ego")
            out = ctl.step(libsumo)
            if out.active:
                active += 1
                if first_state is None:
                    first_state = out.states["ego"]
            if out.done:
                done = out
                break
            libsumo.simulationStep()
    finally:
        libsumo.close()
    assert first_state is not None, "the ego was never taken over"
    # the frame's centre is half a length behind the front bumper SUMO reported
    assert first_state.s_m == pytest.approx(pos0 - 0.5 * first_state.length_m, abs=0.3)
    assert done is not None and not done.failed, (done and done.reason)
    assert active >= 20
