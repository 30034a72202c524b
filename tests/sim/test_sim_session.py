"""SumoSession against real libsumo on the repo net: insertion, moveToXY semantics, validation,
collisions, one-session-per-process guard, FCD output."""

from __future__ import annotations

import math
import shutil

import libsumo
import pytest

from hgtp_sumo.config.base import ConfigError
from hgtp_sumo.sim.commands import InvalidCommandError
from hgtp_sumo.sim.session import SessionActiveError, SimError, SumoSession
from hgtp_sumo.types import Command


def test_inserted_at_exact_initial_state(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(
        ego_start={"s_m": 100.0, "d_m": 0.4, "speed_mps": 31.5, "heading_rad": 0.05},
        human_start={"s_m": 60.0, "lane": 1, "speed_mps": 24.0},
        human_driver={"type": "sumo", "car_following_model": "IDM"},
    ))
    with SumoSession(sc) as sim:
        assert sim.time_s == 0.0 and sim.present == {"ego", "human"}
        ego = sim.state("ego")
        assert (ego.s_m, ego.d_m, ego.heading_rad, ego.speed_mps) == pytest.approx((100.0, 0.4, 0.05, 31.5), abs=1e-9)
        assert (ego.length_m, ego.width_m) == (4.5, 1.8)
        # The SUMO-driven human too: forced to its pose by moveToXY, at its depart speed.
        assert sim.read("human") == pytest.approx((60.0, 3.7, 0.0, 24.0), abs=1e-9)
        assert libsumo.vehicle.getTypeID("human") == "vt_human"
        vt = libsumo.vehicletype
        assert (vt.getAccel("vt_human"), vt.getDecel("vt_human"), vt.getTau("vt_human")) == (2.6, 4.5, 1.0)
        assert (vt.getMaxSpeed("vt_human"), vt.getMinGap("vt_human"), vt.getSpeedDeviation("vt_human")) == (40.0, 2.5, 0.0)
        assert vt.getSpeedDeviation("vt_ego") == 0.0 and vt.getImperfection("vt_ego") == 0.0


def test_commanded_pose_and_speed_reported_back_exactly(make_scenario, scenario_data):
    sc = make_scenario(scenario_data())
    targets = [(103.0, 0.0, 0.0, 30.0), (106.1, 0.3, 0.08, 31.0), (109.2, 0.9, 0.12, 33.5),
               (112.0, 1.2, -0.05, 31.0), (115.0, 1.2, 0.0, 30.0)]
    with SumoSession(sc) as sim:
        for s, d, psi, v in targets:
            sim.read("ego")
            sim.apply("ego", Command(s, d, psi, v))
            sim.step()
            assert sim.read("ego") == pytest.approx((s, d, psi, v), abs=1e-9)
        assert sim.time_s == pytest.approx(0.5)


def test_invalid_commands_rejected_and_not_sent(make_scenario, scenario_data):
    sc = make_scenario(scenario_data())
    bad = {
        "nan s": Command(math.nan, 0.0, 0.0, 30.0),
        "inf speed": Command(103.0, 0.0, 0.0, math.inf),
        "negative speed": Command(103.0, 0.0, 0.0, -1.0),
        "off road": Command(103.0, 9.0, 0.0, 30.0),
        "jump": Command(160.0, 0.0, 0.0, 30.0),
        "backward": Command(95.0, 0.0, 0.0, 30.0),
        "heading": Command(103.0, 0.0, 2.0, 30.0),
    }
    with SumoSession(sc) as sim:
        sim.read("ego")
        for name, cmd in bad.items():
            with pytest.raises(InvalidCommandError, match="ego"):
                sim.apply("ego", cmd)
        sim.step()
        # Nothing was sent: SUMO kept the last valid command (the insertion at 30 m/s, in speed mode 0).
        s, d, psi, v = sim.read("ego")
        assert all(math.isfinite(x) for x in (s, d, psi, v))
        assert d == pytest.approx(0.0, abs=1e-9) and libsumo.vehicle.getLaneID("ego") == "highway_0"

    sc = make_scenario(scenario_data(human_driver={"type": "sumo"}))
    with SumoSession(sc) as sim:
        sim.read("human")
        with pytest.raises(InvalidCommandError, match="driven by SUMO"):
            sim.apply("human", Command(82.4, 3.7, 0.0, 24.0))


def test_sumo_collision_list_is_captured(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(human_start={"s_m": 80.0, "lane": 0, "speed_mps": 30.0}))
    with SumoSession(sc) as sim:
        reports = []
        for k in range(8):  # drive the human straight into the ego's rear
            sim.read("ego"), sim.read("human")
            sim.apply("ego", Command(100.0 + 3.0 * (k + 1), 0.0, 0.0, 30.0))
            sim.apply("human", Command(80.0 + 5.5 * (k + 1), 0.0, 0.0, 33.0))
            reports.append(sim.step())
        hits = [c for r in reports for c in r.collisions]
    assert hits and {hits[0][1], hits[0][2]} == {"ego", "human"}
    # reported at the first step at which the footprints overlap (human front passes ego rear)
    first = next(k for k in range(8) if 80.0 + 5.5 * (k + 1) + 2.25 > 100.0 + 3.0 * (k + 1) - 2.25)
    assert hits[0][0] == pytest.approx(0.1 * (first + 1))


def test_one_session_per_process(make_scenario, scenario_data):
    sc = make_scenario(scenario_data())
    with SumoSession(sc):
        with pytest.raises(SessionActiveError):
            SumoSession(sc).start()
        assert libsumo.vehicle.getIDCount() == 2  # the running one was not closed by the attempt
    with pytest.raises(SimError):  # closed for good after the block
        SumoSession(sc).step()
    with SumoSession(sc) as sim:  # sequential sessions are fine
        assert sim.present == {"ego", "human"}
    assert not libsumo.isLoaded()


def test_session_closes_on_exception(make_scenario, scenario_data):
    sc = make_scenario(scenario_data())
    with pytest.raises(KeyError):
        with SumoSession(sc):
            raise KeyError("boom")
    assert not libsumo.isLoaded()


def test_fixed_options_cannot_be_overridden(make_scenario, scenario_data):
    sc = make_scenario(scenario_data(sumo={"extra_args": ["--collision.action", "teleport"]}))
    with pytest.raises(ConfigError, match="simulation.sumo.extra_args"):
        SumoSession(sc).start()
    assert not libsumo.isLoaded()


def test_net_revalidated_before_start(make_scenario, scenario_data, net_path, tmp_path):
    net = tmp_path / "copy.net.xml"
    shutil.copy(net_path, net)
    sc = make_scenario({**scenario_data(), "road": {"net": str(net)}})
    net.write_text(net.read_text()[: net.stat().st_size // 2])  # truncated after validation: libsumo would SIGSEGV
    with pytest.raises(ConfigError, match="road.net"):
        SumoSession(sc).start()
    assert not libsumo.isLoaded()


def test_fcd_output_written(make_scenario, scenario_data, tmp_path):
    sc = make_scenario(scenario_data())
    fcd = tmp_path / "out" / "fcd.xml"
    with SumoSession(sc, fcd_path=fcd) as sim:
        for _ in range(3):
            s, d, psi, v = sim.read("ego")
            sim.apply("ego", Command(s + 3.0, d, 0.0, 30.0))
            sim.read("human")
            sim.apply("human", Command(sim.read("human")[0] + 2.4, 3.7, 0.0, 24.0))
            sim.step()
    text = fcd.read_text()
    assert '<vehicle id="ego"' in text and '<vehicle id="human"' in text and text.rstrip().endswith("</fcd-export>")
