"""Flows with classes of their own and flows routed from/to edges (config/traffic.py): resolved
at load (the resolved config is complete and reloads to the same hash), kept out of the hash of
scenarios that do not use them, and driven by SUMO as written (real libsumo, the on-ramp net)."""

from __future__ import annotations

import numpy as np
from traffic_helpers import ROOT, run, scenario, traffic_data

from hgtp_sumo.config import load_scenario, parse_scenario
from hgtp_sumo.config.traffic import BG_DISTRIBUTION

ONRAMP = str(ROOT / "sumo_nets" / "onramp.net.xml")


def _ramp_data() -> dict:
    data = traffic_data(ego_s=150.0, duration_s=1.0, warmup_s=45.0, radius_m=1000.0, truck_share=0.0, flows=[
        {"id": "main", "vehs_per_hour": 1200.0, "lanes": [0, 1]},
        {"id": "ramp", "vehs_per_hour": 900.0, "from_edge": "ramp", "to_edge": "out",
         "car": {"desired_speed_mps": 20.0, "desired_speed_dev_mps": 0.0, "tau_s": 1.5}},
    ])
    data["road"] = {"net": ONRAMP, "route": ["in", "merge", "out"]}
    return data


def test_a_flow_from_the_ramp_with_its_own_car_class():
    sc = scenario(_ramp_data())
    tr = sc.config.traffic
    ramp, main = tr.flows[1], tr.flows[0]
    # resolved at load: the flow's keys over the section's (here: the defaults), the rest kept
    assert ramp.own_vtypes and not main.own_vtypes
    assert (ramp.car.desired_speed_mps, ramp.car.tau_s, ramp.car.accel_mps2) == (20.0, 1.5, tr.car.accel_mps2)
    again = parse_scenario(__import__("yaml").safe_load(sc.resolved_yaml()), sc.source)
    assert again.config_hash == sc.config_hash
    _, log = run(_ramp_data())
    assert log.status == "ok", log.reason
    t = log.traffic
    ids, vtypes, desired = np.array(t.ids), np.array(t.vtypes), np.asarray(t.desired_speed_mps)
    from_ramp = np.char.startswith(ids, "ramp.")
    assert from_ramp.any() and (~from_ramp).any(), "both flows must be seen near the ego"
    assert set(vtypes[from_ramp]) == {f"{BG_DISTRIBUTION}.ramp.car"}
    np.testing.assert_allclose(desired[from_ramp], 20.0, atol=1e-6)  # SUMO's speedFactor, exact
    assert set(vtypes[~from_ramp]) == {"hgtp_bg_car"} and np.all(np.abs(desired[~from_ramp] - 20.0) > 1.0)
    # SUMO routed them from the ramp: never in the through lanes upstream of the merge (edge 'in'),
    # seen on the ramp (right of the road, d < 0) or from the merge on; the main flow never there
    s_merge = sc.road.edge_starts_m[1]
    rows_ramp = from_ramp[t.vehicle]
    s, d = t.states[:, 0], t.states[:, 1]
    assert np.all((s[rows_ramp] >= s_merge - 1.0) | (d[rows_ramp] < -1.0))
    assert (d[rows_ramp] < -5.0).any() and np.all(d[~rows_ramp] > -2.0)


def test_shipped_traffic_scenarios_keep_their_run_names():
    # the flow keys are left out of the hash when unset; starts in SUMO's terms are hashed as
    # written (tests/config/test_run_names.py), so these names hold on any install. They change
    # when a setting of the resolved config changes (e.g. a new safety rule's parameters).
    names = {p.stem: load_scenario(p).run_name for p in sorted((ROOT / "scenarios" / "traffic").glob("*.yaml"))}
    assert names == {"dense_curved": "dense_curved-2d008d7d887a", "dense_highway": "dense_highway-cc5632b68ad2",
                     "dense_highway3": "dense_highway3-3b836e313a61", "dense_onramp": "dense_onramp-6dc88c5df16b"}
