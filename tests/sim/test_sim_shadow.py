"""SUMO's next-lane mark of an externally driven car is cleared once the car has left that lane
(sim/shadow.py): a SUMO car in the lane the ego changed out of no longer brakes at its emergency
deceleration when the ego passes it. Real libsumo/TraCI; the controls turn the keeper off and show
the braking it removes (SUMO 1.28; should SUMO fix its side, eclipse-sumo/sumo #7496, the
controls fail and say so)."""

from __future__ import annotations

from pathlib import Path

import libsumo
import numpy as np
import pytest

from hgtp_sumo.policies import build_all
from hgtp_sumo.sim import shadow
from hgtp_sumo.sim.loop import run_episode
from hgtp_sumo.types import Command

S, D, PSI, V = range(4)
NET_PATH = Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml"
SUMO_STALE_MARK = "SUMO no longer keeps a stale next-lane mark (eclipse-sumo/sumo #7496 fixed?): sim/shadow.py may be obsolete"


def test_overlap_side():
    assert shadow.overlap_side(0.0, 1.8, 3.7) == 0
    assert shadow.overlap_side(-0.9, 1.8, 3.7) == 0  # right edge 0.05 m inside the line
    assert shadow.overlap_side(-1.0, 1.8, 3.7) == -1
    assert shadow.overlap_side(1.0, 1.8, 3.7) == 1
    assert shadow.overlap_side(0.95, 1.8, 3.7) == 0  # within SUMO's 1 mm


def _passing(make_scenario, scenario_data, lanechange_duration_s=2.0):
    """The ego (scripted, 26.6 m/s) changes from lane 0 to lane 1 at once and passes, 15 s later,
    a SUMO IDM car at 21.9 m/s in lane 0 that does not change lanes."""
    data = scenario_data(
        ego_start={"s_m": 100.0, "lane": 0, "speed_mps": 26.6}, ego_driver={"type": "scripted", "lane": 1},
        human_start={"s_m": 170.0, "lane": 0, "speed_mps": 21.9},
        human_driver={"type": "sumo", "car_following_model": "IDM", "lane_changing": False, "desired_speed_mps": 21.9},
        duration_s=22.0,
    )
    data["simulation"].setdefault("sumo", {})["lanechange_duration_s"] = lanechange_duration_s
    return make_scenario(data)


def _run(sc):
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok", log.reason
    e, h = log.states[:, 0], log.states[:, 1]
    passed = np.flatnonzero(e[:, S] > h[:, S])
    assert passed.size and 100 < passed[0] < 200  # the ego draws level in lane 1 after ~15 s
    assert np.all(np.abs(e[30:, D] - 3.7) < 1e-6)  # ... long after its lane change ended
    return log, np.diff(h[:, V]) / log.dt_s


def test_sumo_car_does_not_brake_for_the_lane_the_ego_left(make_scenario, scenario_data, monkeypatch):
    sc = _passing(make_scenario, scenario_data)
    syncs = []
    sync = shadow.ShadowKeeper.sync

    def counted(self, vid):
        cleared = sync(self, vid)
        syncs.append((vid, cleared))
        return cleared

    monkeypatch.setattr(shadow.ShadowKeeper, "sync", counted)
    log, accel = _run(sc)
    assert accel.min() > -0.5  # not a single braking step
    assert {v for v, _ in syncs} == {"ego"}  # only the externally driven car is kept
    assert sum(c for _, c in syncs) == 1  # one mark, cleared once, after the lane change

    # Control: without the keeper SUMO brakes the car at its emergency deceleration (9 m/s^2) as
    # the ego's front passes its front, for the lane the ego left 13 s earlier.
    monkeypatch.setattr(shadow.ShadowKeeper, "sync", lambda self, vid: False)
    log0, accel0 = _run(sc)
    assert accel0.min() < -8.0, SUMO_STALE_MARK
    k = int(np.argmin(accel0))
    e, h = log0.states[k], log0.states[k + 1]
    assert 0.0 < (e[0, S] + 2.25) - (h[1, S] + 2.25) < 7.0  # the ego's front just ahead of the car's
    assert np.array_equal(log.states[:, 0], log0.states[:, 0])  # the ego's own trajectory is the same


def test_no_keeper_without_continuous_lane_changes(make_scenario, scenario_data):
    """With ``lanechange_duration_s: 0`` SUMO marks no next lane, and the keeper is not made."""
    from hgtp_sumo.sim.session import SumoSession

    sc = _passing(make_scenario, scenario_data, lanechange_duration_s=0.0)
    with SumoSession(sc) as ses:
        assert ses.shadows is None
    log, accel = _run(sc)
    assert accel.min() > -0.5


def test_taken_over_ego_is_kept_too(tmp_path):
    """attach's EgoLink: the same mark, cleared after the taken-over ego's lane change."""
    from hgtp_sumo.takeover.controller import road_for_route
    from hgtp_sumo.sim.ego_link import EgoLink

    def run(keep: bool) -> float:
        (tmp_path / "t.add.xml").write_text(
            '<additional><vType id="truck" length="12" width="2.5" carFollowModel="IDM" accel="1" decel="4" '
            'emergencyDecel="9" tau="1.5" sigma="0" speedFactor="1" speedDev="0" maxSpeed="21.9"/>'
            '<vType id="av" length="4.5" width="1.8" sigma="0" speedDev="0"/></additional>')
        libsumo.start(["sumo", "-n", str(NET_PATH), "-a", str(tmp_path / "t.add.xml"), "--step-length", "0.1",
                       "--lanechange.duration", "2", "--collision.action", "warn", "--no-step-log", "true"])
        try:
            libsumo.route.add("r", ["highway"])
            libsumo.vehicle.add("truck", "r", typeID="truck", departLane="0", departPos="170", departSpeed="21.9")
            libsumo.vehicle.setLaneChangeMode("truck", 0)
            libsumo.vehicle.add("ego", "r", typeID="av", departLane="0", departPos="100", departSpeed="26.6")
            libsumo.simulationStep()
            link = EgoLink(libsumo, "ego", road_for_route(NET_PATH, ["highway"]), 100.0)
            link.take_over()
            if not keep:
                link.shadows = None
            s0 = libsumo.vehicle.getLanePosition("ego") - 2.25
            worst = 0.0
            for k in range(1, 221):
                t = 0.1 * k
                u = min(t / 3.0, 1.0)  # quintic lane change 0 -> 1 over 3 s
                d = 3.7 * (10 * u**3 - 15 * u**4 + 6 * u**5)
                link.apply(Command(s0 + 26.6 * t, d, 0.0, 26.6))
                libsumo.simulationStep()
                worst = min(worst, libsumo.vehicle.getAcceleration("truck"))
            return worst
        finally:
            libsumo.close()

    assert run(keep=True) > -0.5
    assert run(keep=False) < -8.0, SUMO_STALE_MARK
