"""Pictures of a run that saw 1,000 cars: the ego, its partners and the nearest cars are named,
every other car is one legend entry, and the figures keep their fixed sizes."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from hgtp_sumo.bench.motorway import MotorwaySpec, motorway_road
from hgtp_sumo.config.scenario import SuccessConfig
from hgtp_sumo.metrics import episode
from hgtp_sumo.metrics.named_cars import MAX_NAMED
from hgtp_sumo.metrics.plots import TRAJECTORY_FIGSIZE_IN, XY_FIGSIZE_IN, plot_run, plot_xy, trajectory_figure, \
    xy_figure
from hgtp_sumo.metrics.traffic_plot import TRAFFIC_FIGSIZE_IN, traffic_figure
from hgtp_sumo.types import EpisodeLog, TrafficLog

N_CARS = 1000
N_T = 600  # 60 s at 0.1 s
LANES = (0.0, 3.5, 7.0, 10.5)


def _many_cars() -> EpisodeLog:
    """The ego at 30 m/s in lane 1 and 999 cars in four lanes, each seen for 2-8 s while it
    passes the ego or the ego passes it; the ego's partner the nearest car in lane 2."""
    rng = np.random.default_rng(5)
    t = np.arange(N_T) * 0.1
    states = np.full((N_T, N_CARS, 4), np.nan)
    present = np.zeros((N_T, N_CARS), dtype=bool)
    states[:, 0] = np.column_stack([100.0 + 30.0 * t, np.full(N_T, LANES[1]), np.zeros(N_T), np.full(N_T, 30.0)])
    present[:, 0] = True
    k0 = rng.integers(0, N_T - 20, N_CARS)
    dur = rng.integers(20, 80, N_CARS)
    lane = rng.integers(0, 4, N_CARS)
    rel0 = rng.uniform(-140.0, 140.0, N_CARS)
    dv = rng.uniform(-8.0, 8.0, N_CARS)
    for j in range(1, N_CARS):
        ks = np.arange(k0[j], min(k0[j] + dur[j], N_T))
        tt = t[ks] - t[ks[0]]
        states[ks, j] = np.column_stack([states[ks, 0, 0] + rel0[j] + dv[j] * tt, np.full(ks.size, LANES[lane[j]]),
                                         np.zeros(ks.size), np.full(ks.size, 30.0 + dv[j])])
        present[ks, j] = True
    ids = ("ego",) + tuple(f"car.{j}" for j in range(1, N_CARS))
    partner = np.full((N_T, N_CARS), "", dtype="<U8")
    in_lane2 = present & (np.abs(states[..., 1] - LANES[2]) < 0.1)
    for k in range(N_T - 1):
        c = np.flatnonzero(in_lane2[k])
        if c.size:
            partner[k, 0] = ids[c[np.argmin(np.abs(states[k, c, 0] - states[k, 0, 0]))]]
    replan = np.full((N_T, N_CARS), np.nan)
    replan[:-1, 0] = 2.0
    nan = np.full((N_T, N_CARS), np.nan)
    return EpisodeLog(
        scenario_name="many", config_hash="0" * 12, seed=0, dt_s=0.1, ego_id="ego", vehicle_ids=ids,
        lengths_m=np.full(N_CARS, 4.5), widths_m=np.full(N_CARS, 1.8), lane_centers_m=LANES,
        lane_widths_m=(3.5,) * 4, time_s=t, states=states, present=present, accel_mps2=nan, steer_rad=nan.copy(),
        replan_ms=replan, fallback=np.zeros((N_T, N_CARS), dtype=bool), partner=partner)


@pytest.fixture(scope="module")
def many():
    log = _many_cars()
    return log, episode.compute(log, SuccessConfig(kind="no_collision"))


def _legend_texts(fig) -> list[list[str]]:
    return [[t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes if ax.get_legend() is not None]


def test_the_trajectory_picture_names_a_few_and_groups_the_rest(many, tmp_path):
    log, m = many
    fig = trajectory_figure(log, metrics=m)
    assert tuple(fig.get_size_inches()) == TRAJECTORY_FIGSIZE_IN[:2]
    legends = _legend_texts(fig)
    assert legends and all(len(texts) <= MAX_NAMED + 4 for texts in legends)  # + others, collision, partner, envelope
    road = legends[0]
    assert road[0] == "ego" and f"other cars ({N_CARS - MAX_NAMED})" in road
    assert sum("(partner)" in s for s in road) >= 1 and sum("(nearest)" in s for s in road) >= 1
    # the ego's most frequent partner is named
    q = log.partner[:, 0][log.partner[:, 0] != ""]
    top = max(set(q.tolist()), key=q.tolist().count)
    assert f"{top} (partner)" in road
    # and the written picture is the figure's size
    path = plot_run(log, tmp_path, metrics=m)[0]
    with Image.open(path) as im:
        assert im.size == (round(TRAJECTORY_FIGSIZE_IN[0] * 110), round(TRAJECTORY_FIGSIZE_IN[1] * 110))


def test_the_xy_picture_keeps_its_size(many, tmp_path):
    log, m = many
    road = motorway_road(MotorwaySpec(n_lanes=4, lane_width_m=3.5), 2500.0)
    fig = xy_figure(log, road, metrics=m)
    assert tuple(fig.get_size_inches()) == XY_FIGSIZE_IN
    (texts,) = _legend_texts(fig)
    assert len(texts) == MAX_NAMED + 1 and texts[-1] == f"other cars ({N_CARS - MAX_NAMED})"
    with Image.open(plot_xy(log, road, tmp_path / "xy.png", metrics=m)) as im:
        assert im.size == (round(XY_FIGSIZE_IN[0] * 110), round(XY_FIGSIZE_IN[1] * 110))


def test_the_traffic_picture_of_many_lanes_is_bounded(many):
    log, m = many
    # the same cars as background traffic beside the ego, on a road of eight lanes
    x = log.states
    k, j = np.nonzero(log.present[:, 1:])
    tr = TrafficLog(
        ids=log.vehicle_ids[1:], vtypes=("car",) * (N_CARS - 1), lengths_m=np.full(N_CARS - 1, 4.5),
        widths_m=np.full(N_CARS - 1, 1.8), desired_speed_mps=np.full(N_CARS - 1, 30.0), step=k.astype(np.int32),
        vehicle=j.astype(np.int32), states=x[k, j + 1], accel_mps2=np.zeros(k.size), sample_time_s=log.time_s[::10],
        net_vehicles=np.full(N_T // 10, 500), pending=np.zeros(N_T // 10, dtype=int),
        net_mean_speed_mps=np.full(N_T // 10, 30.0), radius_m=150.0, warmup_s=0.0)
    eight = tuple(3.5 * i for i in range(8))
    one = EpisodeLog(
        scenario_name="many", config_hash="0" * 12, seed=0, dt_s=0.1, ego_id="ego", vehicle_ids=("ego",),
        lengths_m=np.array([4.5]), widths_m=np.array([1.8]), lane_centers_m=eight, lane_widths_m=(3.5,) * 8,
        time_s=log.time_s, states=x[:, :1].copy(), present=log.present[:, :1].copy(),
        accel_mps2=np.full((N_T, 1), np.nan), steer_rad=np.full((N_T, 1), np.nan),
        replan_ms=log.replan_ms[:, :1].copy(), fallback=np.zeros((N_T, 1), dtype=bool), traffic=tr)
    fig = traffic_figure(one)
    w, h = fig.get_size_inches()
    assert w == TRAFFIC_FIGSIZE_IN[0] and h <= TRAFFIC_FIGSIZE_IN[1]
    assert len(fig.axes) == 8
    (texts,) = _legend_texts(fig)
    assert len(texts) <= MAX_NAMED + 5
