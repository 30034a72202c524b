"""``hgtp-sumo table build/show/plot`` through the real CLI entry point."""

from __future__ import annotations

import json

from hgtp_sumo.cli import main

SMALL = ["--set", "x_rel_axis.n=9", "--set", "d_leader_axis.n=5", "--set", "v_rel_axis.n=5", "--set", "horizon_steps=2"]


def test_table_build_show_plot(tmp_path, capsys):
    assert main(["table", "build", "--dim", "3", "--beta", "inf", "--cache-dir", str(tmp_path), *SMALL]) == 0
    path = capsys.readouterr().out.strip()
    assert path.startswith(str(tmp_path)) and path.endswith(".npz")
    assert main(["table", "show", path]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["dim"] == 3 and info["beta"] == "inf" and info["axes"]["x_rel_m"][2] == 9
    lo, hi = info["leader_value_range"]
    assert lo < hi
    out = tmp_path / "v.png"
    assert main(["table", "plot", path, "--slice", "v_rel=2.5", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_table_plot_4d_and_bad_input(tmp_path, capsys):
    four = ["--set", "x_rel_axis.n=5", "--set", "d_leader_axis.n=3", "--set", "d_follower_axis.n=3",
            "--set", "v_rel_axis.n=3", "--set", "horizon_steps=1"]
    assert main(["table", "build", "--dim", "4", "--cache-dir", str(tmp_path), *four]) == 0
    path = capsys.readouterr().out.strip()
    assert main(["table", "plot", path, "--slice", "v_rel=0,d_human=3.7"]) == 0
    assert capsys.readouterr().out.strip().endswith(".png")
    assert main(["table", "plot", path, "--slice", "speed=3"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["table", "build", "--beta", "-2", "--cache-dir", str(tmp_path)]) == 2
    assert "beta" in capsys.readouterr().err
    assert main(["table", "show", str(tmp_path / "missing.npz")]) == 2
    (tmp_path / "junk.npz").write_bytes(b"junk")
    assert main(["table", "show", str(tmp_path / "junk.npz")]) == 2
