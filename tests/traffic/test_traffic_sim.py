"""Background traffic in real SUMO (libsumo, the real 3 km net): warm-up, insertion into running
traffic, the ego's context-subscription observation, enter/leave/teleport/collision/removal of
background cars, insertion backlog, the user's route files, determinism."""

from __future__ import annotations

import math

import libsumo
import numpy as np
import pytest

from hgtp_sumo.runner.run_folder import metrics_to_json
from hgtp_sumo.types import Command
from traffic_helpers import DATA, run, traffic_data


class Recorder:
    """An externally driven constant-speed ego that records every observation and, at the same
    instant, the brute-force answer: every vehicle of the net polled and filtered in the road
    frame (the straight net: s = x - L/2 of the front bumper, d = y + 1.85)."""

    def __init__(self, vid: str, radius_m: float):
        self.vehicle_id = vid
        self.driven_by_sumo = False
        self.radius_m = radius_m
        self.seen: list[dict] = []
        self.polled: list[dict] = []

    def reset(self, road, dt_s, seed):
        self.dt = dt_s

    def act(self, obs):
        me = obs.vehicles[self.vehicle_id]
        self.seen.append({k: v for k, v in obs.vehicles.items() if k != self.vehicle_id})
        poll = {}
        for vid in libsumo.vehicle.getIDList():
            if vid == self.vehicle_id:
                continue
            x, y = libsumo.vehicle.getPosition(vid)
            s = x - 0.5 * libsumo.vehicle.getLength(vid)
            if abs(s - me.s_m) <= self.radius_m:
                poll[vid] = (s, y + 1.85)
        self.polled.append(poll)
        return Command(me.s_m + me.speed_mps * self.dt, me.d_m, 0.0, me.speed_mps, 0.0, 0.0)


def test_observation_is_every_car_within_the_radius_in_the_road_frame():
    rec = Recorder("ego", 150.0)
    sc, log = run(traffic_data(duration_s=3.0), policies=lambda sc: {"ego": rec})
    assert log.status == "ok", log.reason
    assert len(rec.seen) == 30
    for seen, poll in zip(rec.seen, rec.polled):
        assert set(seen) == set(poll)  # the subscription misses nothing and adds nothing
        for vid, (s, d) in poll.items():
            st = seen[vid]
            assert st.s_m == pytest.approx(s, abs=1e-6) and st.d_m == pytest.approx(d, abs=1e-6)
            assert st.length_m in (4.5, 12.0) and st.width_m in (1.8, 2.5)
    assert max(len(p) for p in rec.polled) >= 5  # dense enough to mean something
    # and the log holds exactly those rows
    tr = log.traffic
    assert tr.step.shape[0] == sum(len(p) for p in rec.polled) + len(_row_set(log, 30))


def _row_set(log, k):
    """Rows of the last logged step (the loop reads the final state without asking the ego)."""
    return np.flatnonzero(log.traffic.step == k)


def test_warmup_fills_the_road_and_the_ego_starts_exactly_at_its_start():
    sc, log = run(traffic_data(duration_s=1.0))
    assert log.status == "ok", log.reason
    s0, d0 = log.states[0, 0, 0], log.states[0, 0, 1]
    assert s0 == pytest.approx(400.0, abs=1e-9)  # placed exactly (moveToXY after the add)
    assert d0 == pytest.approx(0.0, abs=1e-9)
    tr = log.traffic
    assert tr.net_vehicles[0] >= 12  # 30 s of 2 x 1500 veh/h (SUMO inserts fewer: the backlog)
    # nothing overlaps the ego's insertion zone: gaps of at least 1 s * 25 m/s ahead and behind
    ego_rows = tr.step == 0
    same_lane = np.abs(tr.states[ego_rows, 1] - d0) < 0.5 * (1.8 + tr.widths_m[tr.vehicle[ego_rows]])
    gaps = np.abs(tr.states[ego_rows, 0][same_lane] - s0) - 0.5 * (4.5 + tr.lengths_m[tr.vehicle[ego_rows]][same_lane])
    assert gaps.size == 0 or gaps.min() > 20.0
    assert any(e.kind == "insertion_clear" for e in log.events) == bool(tr.cleared_at_insertion)


def test_insertion_into_a_car_clears_it_and_records_it():
    """Start the ego exactly on a background car (found in a first run of the same seeded
    traffic, whose warm-up is identical): that car and every car reaching into the zone
    (``max(5 m, 1 s x 25 m/s)`` beyond the ego's bumpers, in its lane band) is removed, recorded and
    never seen again; the cars outside the zone are kept."""
    _, ref = run(traffic_data(ego_s=400.0, duration_s=0.3, radius_m=1500.0))
    assert ref.status == "ok", ref.reason
    tr = ref.traffic
    at0 = tr.step == 0
    ids = np.array(tr.ids)[tr.vehicle[at0]]
    s0, d0, L, W = tr.states[at0, 0], tr.states[at0, 1], tr.lengths_m[tr.vehicle[at0]], tr.widths_m[tr.vehicle[at0]]
    lane0 = np.abs(d0) < 1.0
    far = lane0 & (s0 > 700.0) & (s0 < 1500.0)
    assert far.any(), "the seeded traffic must have a car in lane 0 between 700 and 1500 m"
    k = int(np.flatnonzero(far)[0])
    target, s_t = str(ids[k]), float(s0[k])
    _, log = run(traffic_data(ego_s=s_t, duration_s=0.3, radius_m=1500.0))
    assert log.status == "ok", log.reason
    cleared = set(log.traffic.cleared_at_insertion)
    assert target in cleared
    ev = [e for e in log.events if e.kind == "insertion_clear"]
    assert len(ev) == 1 and set(ev[0].vehicle_id.split(",")) == cleared
    assert not cleared & set(log.traffic.ids)  # removed: never observed
    # the zone (ego 4.5 m long, 1.8 m wide): cars there in the reference are the cleared ones;
    # 3 m of slack for the one step the reference's cars moved after the warm-up
    reach = np.abs(s0 - s_t) - 0.5 * (4.5 + L)
    band = np.abs(d0) < 0.5 * (1.8 + W)
    inside, outside = band & (reach < 25.0 - 3.0), ~band | (reach > 25.0 + 3.0)
    assert set(ids[inside]) <= cleared and not set(ids[outside]) & cleared
    assert set(ids[outside & (np.abs(s0 - 400.0) > 60.0)]) <= set(np.array(log.traffic.ids)[log.traffic.vehicle[log.traffic.step == 0]])


def test_cars_enter_and_leave_the_radius():
    # a slow ego: the traffic in the left lane comes from behind, passes it and drives away
    sc, log = run(traffic_data(duration_s=8.0, radius_m=60.0, ego_speed=12.0))
    assert log.status == "ok", log.reason
    tr = log.traffic
    first = np.array([tr.step[tr.vehicle == j].min() for j in range(len(tr.ids))])
    last = np.array([tr.step[tr.vehicle == j].max() for j in range(len(tr.ids))])
    n = log.time_s.shape[0]
    assert (first > 0).any(), "a car entered the radius"
    assert (last < n - 1).any(), "a car left the radius"
    ego_s = log.states[tr.step, 0, 0]
    assert np.all(np.abs(tr.states[:, 0] - ego_s) <= 60.0 + 1e-9)


def test_same_seed_same_traffic_other_seed_other_traffic():
    _, a = run(traffic_data(duration_s=2.0, seed=5))
    _, b = run(traffic_data(duration_s=2.0, seed=5))
    _, c = run(traffic_data(duration_s=2.0, seed=6))
    assert a.traffic.ids == b.traffic.ids and np.array_equal(a.traffic.states, b.traffic.states)
    assert a.trajectory_hash() == b.trajectory_hash()
    assert a.traffic.ids != c.traffic.ids or not np.array_equal(a.traffic.states, c.traffic.states)


def _first_near(log, ahead=True):
    tr = log.traffic
    rows = np.flatnonzero(tr.step == 0)
    rel = tr.states[rows, 0] - log.states[0, 0, 0]
    pick = rows[np.argmin(np.where(rel > 0 if ahead else rel < 0, np.abs(rel), np.inf))]
    return tr.ids[tr.vehicle[pick]]


def test_background_teleport_is_recorded_and_the_episode_goes_on():
    _, probe = run(traffic_data(duration_s=0.5))
    victim = _first_near(probe)
    _, log = run(traffic_data(duration_s=2.0, faults=[{"kind": "teleport", "at_s": 0.5, "vehicle": victim}]))
    assert log.status == "ok", log.reason
    ev = [e for e in log.events if e.kind == "bg_teleport"]
    assert ev and ev[0].vehicle_id == victim and "jumped +6" in ev[0].detail


def test_background_collision_is_seen_by_both_and_attributed():
    from hgtp_sumo.config.scenario import SuccessConfig
    from hgtp_sumo.metrics import compute

    _, probe = run(traffic_data(duration_s=0.5))
    tr = probe.traffic
    rows = np.flatnonzero(tr.step == 0)
    ahead = rows[tr.states[rows, 0] > probe.states[0, 0, 0] + 20.0]
    a, b = (tr.ids[tr.vehicle[r]] for r in ahead[:2])
    _, log = run(traffic_data(duration_s=1.5, faults=[{"kind": "collide", "at_s": 0.3, "vehicle": a, "other": b}]))
    assert log.status == "ok", log.reason
    m = compute(log, SuccessConfig(kind="no_collision"))
    cols = m.traffic.collisions
    assert len(cols) == 1 and set(cols[0].vehicles) == {a, b}
    assert cols[0].source == "both" and not cols[0].ego_involved
    assert metrics_to_json(m)["traffic"]["other_collision_count"] == 1


def test_partner_leaving_the_net_and_a_removed_car_are_recorded():
    # the ego near the end of the road: cars ahead of it within the radius reach the end and arrive
    _, probe = run(traffic_data(ego_s=2700.0, warmup_s=170.0, duration_s=0.5))
    gone = _first_near(probe, ahead=False)
    _, log = run(traffic_data(ego_s=2700.0, warmup_s=170.0, duration_s=10.0,
                              faults=[{"kind": "remove_vehicle", "at_s": 1.0, "vehicle": gone}]))
    assert log.status == "ok", log.reason
    kinds = {e.kind for e in log.events}
    assert "bg_arrived" in kinds
    vanished = [e for e in log.events if e.kind == "bg_vanished"]
    assert [e.vehicle_id for e in vanished] == [gone]
    tr = log.traffic
    j = tr.ids.index(gone)
    assert tr.step[tr.vehicle == j].max() <= 10  # never observed after its removal at 1.0 s


def test_missing_fault_target_is_recorded():
    _, log = run(traffic_data(duration_s=1.0, faults=[{"kind": "remove_vehicle", "at_s": 0.2, "vehicle": "nobody.1"}]))
    assert log.status == "ok"
    assert [e.kind for e in log.events if e.vehicle_id == "nobody.1"] == ["fault_target_missing"]


def test_flow_that_cannot_insert_is_in_the_results():
    from hgtp_sumo.config.scenario import SuccessConfig
    from hgtp_sumo.metrics import compute

    data = traffic_data(duration_s=3.0, flows=[{"id": "jam", "vehs_per_hour": 6000.0, "lanes": [0]}])
    _, log = run(data)
    m = metrics_to_json(compute(log, SuccessConfig(kind="no_collision")))["traffic"]
    assert m["insertion_backlog_final"] > 20
    assert m["insertion_backlog_by_flow_final"]["jam_l0"] == m["insertion_backlog_final"]
    assert m["insertion_backlog_max"] >= m["insertion_backlog_final"]


def test_users_route_file_drives_its_vehicles():
    data = traffic_data(duration_s=2.0, flows=[], route_files=[str(DATA / "own_traffic.rou.xml")], warmup_s=20.0)
    _, log = run(data)
    assert log.status == "ok", log.reason
    tr = log.traffic
    assert "slowbus" in tr.vtypes and "fast_car" in tr.vtypes
    assert any(i.startswith("own.") for i in tr.ids)


def test_sumo_driven_ego_in_traffic():
    """SUMO drives the ego with the driver's own car-following model and parameters (IDM, accel
    2.6, decel 4.5 m/s^2, desired 30 m/s): started at 30 m/s behind slower traffic it closes in,
    brakes at its comfortable deceleration (never beyond) to its leader's speed and follows at a
    safe gap; its acceleration never exceeds IDM's free-road value ``a (1 - (v / v0)^4)``, which
    it follows exactly (SUMO's Euler step) on an empty road."""
    from hgtp_sumo.config.scenario import SuccessConfig
    from hgtp_sumo.metrics import compute

    drv = {"type": "sumo", "desired_speed_mps": 30.0}
    _, free = run(traffic_data(duration_s=2.0, vph=50.0, ego_driver=drv))
    assert free.status == "ok" and free.traffic.step.size == 0  # nobody within the radius
    vf = free.states[:, 0, 3]
    np.testing.assert_allclose(np.diff(vf) / np.diff(free.time_s), 2.6 * (1.0 - (vf[:-1] / 30.0) ** 4), atol=1e-6)
    _, log = run(traffic_data(duration_s=6.0, ego_speed=30.0, ego_driver=drv))
    assert log.status == "ok", log.reason
    assert np.all(np.isfinite(log.states[:, 0])) and log.traffic.step.size > 0
    v = log.states[:, 0, 3]
    acc = np.diff(v) / np.diff(log.time_s)
    assert v.max() <= 30.0 + 1e-9  # its desired speed (not the 50 m/s limit, not maxSpeed 40)
    assert acc.min() >= -4.5 - 1e-6 and acc.min() <= -4.0  # braked, at its decel, not an emergency
    assert np.all(acc <= 2.6 * (1.0 - (v[:-1] / 30.0) ** 4) + 1e-6)
    m = compute(log, SuccessConfig(kind="no_collision")).traffic
    assert not m.ego_collisions and not log.sumo_collisions
    assert m.ego_min_gap_m > 2.5  # its minGap
    # it follows: at the end its speed is its leader's (the car it came closest to) within 0.5 m/s
    tr = log.traffic
    last = np.flatnonzero((tr.step == tr.step.max()) & (np.array(tr.ids)[tr.vehicle] == m.ego_min_gap_vehicle))
    assert last.size == 1 and tr.states[last[0], 0] > log.states[-1, 0, 0]
    assert abs(v[-1] - tr.states[last[0], 3]) < 0.5
