"""``hgtp-sumo takeovers FILE``: configurations x vehicle selectors (a flow's every k-th vehicle,
a route's, a sample, ids) as one batch with one summary per net; its bad input as one line naming
the file and the key, before any simulation starts (real libsumo runs of the S-bend net)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hgtp_sumo.bench.traffic_cfg import write_traffic_sumocfg
from hgtp_sumo.config.base import ConfigError
from hgtp_sumo.config.takeover_sweep import load_takeover_sweep

C2C3 = "c2a c2b c2c c2d c2e c2f c2g c2h c3a c3b c3c c3d"


@pytest.fixture
def cfg(tmp_path) -> Path:
    # the flow 'bg' on route 'through' every 6 s from 0 s before 50 s (bg.0 .. bg.8), the ego at 4 s
    return write_traffic_sumocfg(tmp_path / "u", vehs_per_hour=600.0, ego_depart_s=4.0, end_s=50.0, ego_route=C2C3,
                                 step_s=0.5)


def _sweep(tmp_path: Path, takeovers: list, **extra) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump({"name": "mine", "takeovers": takeovers, **extra}))
    return path


def test_selectors_pick_the_vehicles_of_a_flow_a_route_a_sample_and_ids(tmp_path, cfg):
    rel = str(cfg.relative_to(tmp_path))  # relative to the sweep file
    sw = load_takeover_sweep(_sweep(tmp_path, [{"sumocfg": rel, "flow": "bg", "every": 4}]))
    assert sw.egos == {cfg.resolve(): ("bg.0", "bg.4", "bg.8")}
    sw = load_takeover_sweep(_sweep(tmp_path, [{"sumocfg": rel, "route": "through", "every": 3},
                                               {"sumocfg": rel, "ids": ["ego", "bg.3"]}]))
    assert sw.egos == {cfg.resolve(): ("bg.0", "bg.3", "bg.6", "ego")}  # one batch per configuration
    sw = load_takeover_sweep(_sweep(tmp_path, [{"sumocfg": rel, "sample": 2}]))
    assert sw.egos == {cfg.resolve(): ("bg.0", "bg.4")}  # as --ego-sample 2


@pytest.mark.parametrize("entry, key, says", [
    ({"flow": "nope"}, "takeovers.0.flow", "no vehicle of flow 'nope' departs"),
    ({"route": "r9", "every": 2}, "takeovers.0.route", "its routes with departures known before SUMO runs: through"),
    ({"ids": ["ego", "ghost"]}, "takeovers.0.ids.1", "no vehicle 'ghost' departs"),
    ({"sample": 11}, "takeovers.0.sample", "11 takeovers asked, but only 10 vehicles"),
    ({"flow": "bg", "ids": ["ego"]}, "takeovers.0", "expected exactly one of flow, route, sample or ids"),
    ({"sample": 2, "every": 2}, "takeovers.0", "every: applies to a flow or route selector"),
])
def test_a_bad_selector_names_the_file_and_the_key(tmp_path, cfg, entry, key, says):
    path = _sweep(tmp_path, [{"sumocfg": str(cfg), **entry}])
    with pytest.raises(ConfigError) as err:
        load_takeover_sweep(path)
    assert err.value.source == str(path.resolve()) and err.value.key == key and says in err.value.message


def test_a_missing_configuration_and_bad_controller_settings_are_refused(tmp_path, cfg):
    with pytest.raises(ConfigError, match=r"sweep.yaml: takeovers.0.sumocfg: .*nothere.sumocfg"):
        load_takeover_sweep(_sweep(tmp_path, [{"sumocfg": "nothere.sumocfg", "flow": "bg"}]))
    with pytest.raises(ConfigError, match=r"sweep.yaml: controller\.driver"):
        load_takeover_sweep(_sweep(tmp_path, [{"sumocfg": str(cfg), "flow": "bg"}], controller={"driver": {"type": "?"}}))


def test_a_sweep_runs_every_selected_takeover_as_one_batch_with_a_summary_per_net(tmp_path, cfg):
    path = _sweep(tmp_path, [{"sumocfg": str(cfg), "flow": "bg", "every": 5}], compare=False,
                  controller={"outputs": {"plot": False}})
    proc = subprocess.run([sys.executable, "-m", "hgtp_sumo", "takeovers", str(path), "--out", str(tmp_path / "out"),
                           "--workers", "2"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((tmp_path / "out" / "takeovers-mine.json").read_text())
    net = data["nets"][str(cfg.resolve())]
    assert net["takeovers"] == 2 and data["total"]["takeovers"] == 2
    assert f"total_takeovers_ok: {data['total']['takeovers_ok']}" in proc.stdout
    rows = json.loads((tmp_path / "out" / "sample-traffic.json").read_text())["rows"]
    assert [r["ego"] for r in rows] == ["bg.0", "bg.5"]
    assert all((Path(r["run"]) / "metrics.json").is_file() for r in rows)
