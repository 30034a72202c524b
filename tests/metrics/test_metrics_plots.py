"""The run pictures are written, are real images of the expected size, and cope with odd logs."""

from __future__ import annotations

import numpy as np
from metrics_logs import build_log, straight
from PIL import Image

from hgtp_sumo.metrics import animate_run, plot_run, plot_trajectory

N_T = 80
T = np.arange(N_T) * 0.1


def _log(**kw):
    ego = straight(N_T, 100.0, 0.0, 33.0)
    ego[:, 1] = np.interp(T, [0.0, 2.0, 4.0, 8.0], [0.0, 0.0, 3.7, 3.7])
    ego[:, 2] = np.gradient(ego[:, 1], T) / 33.0  # small heading while changing lane
    hum = straight(N_T, 110.0, 3.7, 30.0)
    return build_log(np.stack([ego, hum], 1), **kw)


def test_plot_run_writes_the_trajectory_png(tmp_path):
    paths = plot_run(_log(), tmp_path / "run")
    assert paths == [tmp_path / "run" / "trajectory.png"]
    data = paths[0].read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    with Image.open(paths[0]) as im:
        w, h = im.size
        assert w > 1000 and h > 800
        # Not a blank canvas: many distinct colours (lanes, time colour map, two cars).
        assert len(im.convert("RGB").getcolors(maxcolors=1 << 20)) > 200
    assert not list((tmp_path / "run").glob(".*"))  # no temporary files left behind


def test_plot_with_absent_vehicle_collision_and_single_vehicle(tmp_path):
    present = np.ones((N_T, 2), dtype=bool)
    present[:20, 1] = False
    log = _log(present=present)
    # Put the human on top of the ego for a while: the collision marker path is exercised.
    log.states[40:45, 1, :2] = log.states[40:45, 0, :2]
    p = plot_trajectory(log, tmp_path / "a.png")
    assert p.stat().st_size > 20_000
    solo = build_log(straight(N_T, 100.0, 0.0, 30.0)[:, None, :])
    assert plot_trajectory(solo, tmp_path / "solo.png").stat().st_size > 10_000


def test_animated_gif_has_frames(tmp_path):
    p = animate_run(_log(), tmp_path / "run.gif", max_frames=12)
    with Image.open(p) as im:
        assert im.format == "GIF" and im.n_frames == 12
        im.seek(0)
        first = np.asarray(im.convert("RGB"))
        im.seek(11)
        last = np.asarray(im.convert("RGB"))
    assert first.shape == last.shape and np.any(first != last)  # the cars moved
    short = _log()
    short = build_log(short.states[:15])  # a short run keeps the full-size GIF cheap
    paths = plot_run(short, tmp_path / "r", gif=True)
    assert [q.name for q in paths] == ["trajectory.png", "trajectory.gif"]
