"""The package's episode metrics (long format, nearby pairs) against the reference computation
(every pair at every step, :mod:`reference_metrics`), to 1e-9: on the shipped scenarios' logs
(short real-SUMO runs), on the authors' 112 logged runs, on synthetic motorway logs with hundreds
of cars (both log forms, with collisions put in) and on constructed logs that decide ties and the
far-pair bound of the smallest TTC. (The fixtures of the other tests of this folder are compared
by ``conftest.py``.)"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from metrics_logs import build_log, straight
from reference_metrics import assert_same, reference_compute

from hgtp_sumo.bench.motorway import MotorwaySpec, listed_log, simulate, traffic_log
from hgtp_sumo.config import load_scenario
from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import episode
from hgtp_sumo.metrics.pairs import near_pairs
from hgtp_sumo.types import S

ROOT = Path(__file__).resolve().parents[2]
NOCOL = SuccessConfig(kind="no_collision")

#: Shipped scenarios, run for a few seconds each: straight and route roads, an on-ramp (approach
#: lanes), three lanes, collisions (the envelope off), background traffic.
SHIPPED = (
    ("overtaking", ()),
    ("hard_merge", ()),
    ("curved_overtaking", ()),
    ("onramp_merge", ()),
    ("highway3_merge", ()),
    ("safety/cut_in", ("safety.enabled=false",)),
    ("safety/stopped_car", ("safety.enabled=false",)),
    ("traffic/dense_highway", ("traffic.warmup_s=30",)),
    ("traffic/dense_onramp", ("traffic.warmup_s=30",)),
)


@pytest.mark.parametrize("name,overrides", SHIPPED, ids=[s[0] for s in SHIPPED])
def test_shipped_scenarios(name, overrides, compute_checked_against_the_reference):
    from hgtp_sumo.policies import build_all
    from hgtp_sumo.sim.loop import run_episode

    sc = load_scenario(ROOT / "scenarios" / f"{name}.yaml", ["simulation.duration_s=5", *overrides])
    log = run_episode(sc, build_all(sc))
    assert log.status == "ok", log.reason
    episode.compute(log, sc.config.success)  # compared with the reference by conftest's wrapper
    assert len(compute_checked_against_the_reference) == 1


def test_the_authors_runs():
    from hgtp_sumo.reproduce.authors_data import episode_log, load_authors_runs

    runs = load_authors_runs()
    assert len(runs) == 112
    for run in runs:
        log = episode_log(run)
        assert_same(episode.compute(log, NOCOL), reference_compute(log, NOCOL), path=run.id)


def _collide(log, pairs: list[tuple[int, int, int]]) -> None:
    """Put vehicle ``j`` onto vehicle ``i`` (2 m ahead, 0.3 m to the side) at steps ``k..k+4``."""
    for i, j, k in pairs:
        ks = np.arange(k, k + 5)
        log.states[ks, j, :2] = log.states[ks, i, :2] + [2.0, 0.3]
        log.present[ks, j] = True
        log.states[ks, j, 2:] = log.states[ks, i, 2:]


def _partners_at(log, k: int, n: int) -> list[int]:
    """``n`` vehicles other than the ego present at step ``k``."""
    return [int(j) for j in np.flatnonzero(log.present[k])[1:n + 1]]


@pytest.fixture(scope="module")
def motion():
    return simulate(MotorwaySpec(duration_s=40.0, band_m=500.0, seed=7))


def test_a_synthetic_motorway_listed(motion, compute_checked_against_the_reference):
    log = listed_log(motion)
    a = _partners_at(log, 100, 1)[0]
    b, c = _partners_at(log, 200, 2)
    d, e = _partners_at(log, 300, 2)
    _collide(log, [(0, a, 100), (b, c, 200), (d, e, 300)])
    log.states[50:53, a, 1] = np.nan  # present but without a state: not a sample
    got = episode.compute(log, NOCOL)  # compared with the reference by conftest's wrapper
    assert len(compute_checked_against_the_reference) == 1
    # the log exercised what it should
    assert len(log.vehicle_ids) > 60
    assert len(got.collisions) >= 3 and any("ego" in c.vehicles for c in got.collisions)
    assert len(got.lane_changes) >= 5 and got.min_ttc_s == 0.0
    assert sum(np.isfinite(h.min_ttc_s) for h in got.ego_humans) > 5


def test_a_synthetic_motorway_traffic(motion, compute_checked_against_the_reference):
    log = traffic_log(motion)
    tr = log.traffic
    # two background cars on top of each other for five steps
    k0 = 100
    rows = np.flatnonzero(tr.step == k0)
    va, vb = tr.vehicle[rows[0]], tr.vehicle[rows[1]]
    for k in range(k0, k0 + 5):
        ra = np.flatnonzero((tr.step == k) & (tr.vehicle == va))
        rb = np.flatnonzero((tr.step == k) & (tr.vehicle == vb))
        if ra.size and rb.size:
            tr.states[rb[0], :2] = tr.states[ra[0], :2] + [1.5, 0.2]
    got = episode.compute(log, NOCOL)
    assert len(compute_checked_against_the_reference) == 1
    assert {tr.ids[va], tr.ids[vb]} in [set(c.vehicles) for c in got.traffic.collisions]
    assert got.traffic.n_background_seen > 60


def test_ttc_ties_go_to_the_first_pair_and_the_first_step():
    # two pairs in two lanes with the same gap (20 m centre to centre) and closing speed (5 m/s) at
    # every step (positions held, speeds as given): the same TTC to the last bit everywhere
    n_t = 30
    cars = [straight(n_t, 0.0, 0.0, 30.0), straight(n_t, 200.0, 3.7, 30.0), straight(n_t, 220.0, 3.7, 25.0),
            straight(n_t, 20.0, 0.0, 25.0)]
    for c in cars:
        c[:, 0] = c[0, 0]
    m = episode.compute(build_log(np.stack(cars, 1)), NOCOL)
    assert m.min_ttc_s == (20.0 - 4.5) / 5.0
    assert m.min_ttc_vehicles == ("ego", "h3") and m.min_ttc_time_s == 0.0  # (0, 3) before (1, 2), step 0


def test_a_far_pair_with_the_smallest_ttc_is_found():
    # near pairs closing slowly everywhere; one pair 120 m apart closing at 40 m/s for one step
    n_t = 40
    cars = [straight(n_t, 0.0, 0.0, 30.0), straight(n_t, 12.0, 0.0, 29.5), straight(n_t, 24.0, 0.0, 29.0),
            straight(n_t, -120.0, 3.7, 30.0), straight(n_t, 0.0, 3.7, 30.0)]
    cars[3][20, 3] = 70.0  # a speed spike of car 3 at one step: TTC (120 - 4.5) / 40 = 2.9 s
    log = build_log(np.stack(cars, 1))
    m = episode.compute(log, NOCOL)
    assert m.min_ttc_vehicles == ("h3", "h4") and m.min_ttc_time_s == log.time_s[20]
    assert m.min_ttc_s == pytest.approx((120.0 - 4.5) / 40.0)


def test_the_pair_scan_visits_only_nearby_pairs(motion):
    # the work of the scan grows with the cars near each other, not with all pairs of a step
    log = listed_log(motion)
    rows, _ = episode._present_rows(log.states, log.present, log.lengths_m, log.widths_m)
    near = near_pairs(rows.step, rows.veh, rows.s, rows.d, rows.hs, rows.hd, rows.u)
    per_step = np.bincount(rows.step)
    all_pairs = int(np.sum(per_step * (per_step - 1) // 2))
    assert near.pairs_visited < 0.5 * all_pairs
    spread = float(np.ptp(log.states[..., S][log.present]))
    assert spread > 1000.0
