"""The others' predictions (scene/predict.py): constant velocity exactly; IDM against hand cases."""

import math

import numpy as np
import pytest

from hgtp_sumo.config.tactical import IdmPredictionConfig
from hgtp_sumo.scene import predict


def test_constant_velocity_is_exact():
    x0 = np.array([[100.0, 3.7, 0.02, 30.0], [50.0, 0.0, 0.0, 0.0]])
    P = predict.constant_velocity(x0, 5, 0.1)
    k = np.arange(6) * 0.1
    np.testing.assert_allclose(P[0, :, 0], 100.0 + k * 30.0 * math.cos(0.02), rtol=0, atol=1e-12)
    np.testing.assert_allclose(P[0, :, 1], 3.7 + k * 30.0 * math.sin(0.02), rtol=0, atol=1e-12)
    assert np.all(P[0, :, 2] == 0.02) and np.all(P[0, :, 3] == 30.0)
    assert np.all(P[1, :, 0] == 50.0)


def test_idm_keeps_speed_on_a_free_road_and_brakes_behind_a_slow_car():
    cfg = IdmPredictionConfig()
    x0 = np.array([[100.0, 0.0, 0.0, 30.0], [400.0, 3.7, 0.0, 25.0]])
    P = predict.idm(x0, np.array([4.5, 4.5]), 10, 0.1, cfg, 1.85)
    np.testing.assert_allclose(P[:, :, 3], [[30.0] * 11, [25.0] * 11])  # each at its own speed
    # a car 20 m ahead at 20 m/s in the same lane (a context car at constant velocity)
    P = predict.idm(x0[:1], np.array([4.5]), 10, 0.1, cfg, 1.85, np.array([[124.5, 0.2, 0.0, 20.0]]), np.array([4.5]))
    v = P[0, :, 3]
    assert np.all(np.diff(v) < 0.0) and v[-1] < 30.0 - 0.5
    assert np.all(np.diff(v) >= -cfg.max_decel_mps2 * 0.1 - 1e-12)
    assert np.all(P[0, :, 1] == 0.0) and np.all(P[0, :, 2] == 0.0)  # keeps its lane
    # the first step is exactly IDM's acceleration
    gap = 124.5 - 100.0 - 4.5
    s_star = 2.5 + 30.0 * 1.0 + 30.0 * 10.0 / (2.0 * math.sqrt(2.6 * 4.5))
    a = max(2.6 * (1.0 - 1.0 - (s_star / gap) ** 2), -9.0)
    assert v[1] == pytest.approx(30.0 + 0.1 * a, rel=1e-12)


def test_idm_does_not_depend_on_the_order_of_the_cars():
    cfg = IdmPredictionConfig(desired_speed_mps=33.0)
    x0 = np.array([[100.0, 0.0, 0.0, 30.0], [130.0, 0.1, 0.0, 22.0], [160.0, -0.1, 0.0, 28.0], [110.0, 3.7, 0.0, 31.0]])
    L = np.array([4.5, 12.0, 4.5, 4.5])
    P = predict.idm(x0, L, 8, 0.1, cfg, 1.85)
    perm = [2, 0, 3, 1]
    Q = predict.idm(x0[perm], L[perm], 8, 0.1, cfg, 1.85)
    np.testing.assert_array_equal(P[perm], Q)
