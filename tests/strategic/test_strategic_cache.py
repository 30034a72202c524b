"""The content-addressed table cache: hit, miss, corrupt, partial, other settings, concurrency."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from hgtp_sumo.config.strategic import StrategicConfig
from hgtp_sumo.strategic.cache import default_cache_dir, get_or_build, lookup_or_build, table_path
from hgtp_sumo.strategic.table import ValueTable

SMALL = dict(x_rel_axis={"n": 7}, d_leader_axis={"n": 5}, v_rel_axis={"n": 5}, horizon_steps=3)


def _cfg(**over):
    return StrategicConfig.preset("paper_3d", **{**SMALL, **over})


def test_miss_then_hit(tmp_path):
    cfg = _cfg()
    first = lookup_or_build(cfg, tmp_path)
    assert first.built and first.reason == "miss" and first.path.exists()
    assert first.path == table_path(cfg, tmp_path) and cfg.content_hash() in first.path.name
    second = lookup_or_build(cfg, tmp_path)
    assert not second.built and second.reason == "hit"
    np.testing.assert_array_equal(second.table.leader, first.table.leader)
    assert get_or_build(cfg, tmp_path).content_hash == cfg.content_hash()


def test_corrupt_and_partial_files_are_rebuilt(tmp_path):
    cfg = _cfg()
    path = lookup_or_build(cfg, tmp_path).path
    good = path.read_bytes()
    for bad in (good[: len(good) // 3], b"\0" * 100, b""):
        path.write_bytes(bad)
        res = lookup_or_build(cfg, tmp_path)
        assert res.built and res.reason.startswith("rejected")
        assert ValueTable.load(path).config == cfg


def test_never_loads_a_table_built_for_other_settings(tmp_path):
    a, b = _cfg(), _cfg(beta=0.25)
    pa = lookup_or_build(a, tmp_path).path
    # plant a's table where b's belongs: it must be rejected and rebuilt
    pb = table_path(b, tmp_path)
    pb.write_bytes(pa.read_bytes())
    res = lookup_or_build(b, tmp_path)
    assert res.built and "other settings" in res.reason
    assert res.table.config == b and ValueTable.load(pb).config == b
    assert not np.array_equal(res.table.follower, ValueTable.load(pa).follower)


def test_default_cache_dir_env(monkeypatch, tmp_path):
    monkeypatch.setenv("HGTP_SUMO_CACHE", str(tmp_path / "a"))
    assert default_cache_dir() == tmp_path / "a"
    monkeypatch.delenv("HGTP_SUMO_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert default_cache_dir() == tmp_path / "x" / "hgtp_sumo"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert str(default_cache_dir()).endswith(os.path.join(".cache", "hgtp_sumo"))


def test_two_processes_building_the_same_table(tmp_path):
    code = (
        "import sys; from hgtp_sumo.config.strategic import StrategicConfig;"
        "from hgtp_sumo.strategic.cache import get_or_build;"
        f"t = get_or_build(StrategicConfig.preset('paper_3d', **{SMALL!r}), sys.argv[1]);"
        "print(t.content_hash)"
    )
    procs = [subprocess.Popen([sys.executable, "-c", code, str(tmp_path)], stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300)[0].strip() for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert outs[0] == outs[1] == _cfg().content_hash()
    files = sorted(tmp_path.iterdir())
    assert [f.name for f in files] == [table_path(_cfg(), tmp_path).name]  # no temp files left
    assert ValueTable.load(files[0]).config == _cfg()
