"""The rows the envelope hands its kernel for the cars in range: the car-following row of each
car is its model's (:func:`~hgtp_sumo.safety.courtesy.cf_row`) whether the model object is new,
reused or equal to another, the rows and ids follow the observation, and the models kept by
object stay bounded when every step brings new objects."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hgtp_sumo.config.safety import SafetyConfig
from hgtp_sumo.road import load_road
from hgtp_sumo.safety import envelope as E
from hgtp_sumo.safety.courtesy import N_CF, cf_row
from hgtp_sumo.types import CarFollowing, Observation, VehicleState

ROAD = load_road(Path(__file__).resolve().parents[2] / "sumo_nets" / "highway2.net.xml")


def _row(cf: CarFollowing | None) -> list[float]:
    if cf is None:
        return [0.0] * N_CF
    buf = np.empty(N_CF)
    cf_row(cf, buf)
    return buf.tolist()


def test_rows_follow_the_observation_and_each_cars_model():
    env = E.SafetyEnvelope(SafetyConfig(), ROAD, 0.1, 4.5, 1.8)
    idm = CarFollowing("IDM", 2.6, 4.5, 9.0, 1.0, 2.5, 31.8)
    krauss = CarFollowing("Krauss", 2.6, 4.5, 9.0, 1.0, 2.5, 33.0)
    for step in range(4):
        models = [idm, krauss, CarFollowing("IDM", 2.6, 4.5, 9.0, 1.0, 2.5, 31.8), None] * 4  # new objects each step
        cars = {"ego": VehicleState(200.0, 0.0, 0.0, 25.0, 4.5, 1.8)}
        for k, cf in enumerate(models):
            cars[f"c{k}"] = VehicleState(200.0 + 7.0 * (k - 8) + step, 3.7 * (k % 2), 0.0, 24.0, 4.5, 1.8, cf)
        others, cfs, _, ids, bad = env._situation(Observation(0.1 * step, step, 0.1, "ego", cars, {}), "ego")
        assert not bad and ids == [f"c{k}" for k in range(len(models))]
        assert others.tolist() == [[c.s_m, c.d_m, c.heading_rad, c.speed_mps, c.length_m, c.width_m]
                                   for c in (cars[i] for i in ids)]
        assert cfs.tolist() == [_row(cf) for cf in models]


def test_models_kept_by_object_stay_bounded():
    env = E.SafetyEnvelope(SafetyConfig(), ROAD, 0.1, 4.5, 1.8)
    ego = VehicleState(200.0, 0.0, 0.0, 25.0, 4.5, 1.8)
    for step in range(E._CF_IDS_MAX + 10):
        cf = CarFollowing("IDM", 2.6, 4.5, 9.0, 1.0, 2.5, 20.0 + (step % 7))
        cars = {"ego": ego, "a": VehicleState(180.0, 3.7, 0.0, 24.0, 4.5, 1.8, cf)}
        _, cfs, _, _, _ = env._situation(Observation(0.0, step, 0.1, "ego", cars, {}), "ego")
        assert cfs[0].tolist() == _row(cf)
    assert len(env._cf_by_id) <= E._CF_IDS_MAX
