"""The run metrics against closed forms (one definition for the plant, the sim and the report)."""

import math

import numpy as np

from tdcflc.metrics import METRIC_NAMES, joint_metrics, rms, total_variation


def test_metrics_of_a_sine_error_and_a_square_wave_torque():
    t = np.arange(10_000) / 10_000.0  # 1 s at 10 kHz
    e = 0.02 * np.sin(2 * np.pi * 10 * t)  # [rad]
    tau = np.where(np.sin(2 * np.pi * 5 * t) >= 0, 1.5, -1.5)  # 5 Hz square wave [N m]
    m = joint_metrics(e, tau)
    assert set(m) == set(METRIC_NAMES)
    assert math.isclose(m["rms_error_rad"], 0.02 / math.sqrt(2), rel_tol=1e-9)
    assert math.isclose(m["rms_error_deg"], math.degrees(0.02 / math.sqrt(2)), rel_tol=1e-9)
    assert math.isclose(m["max_error_rad"], 0.02, rel_tol=1e-6)
    assert m["rms_torque_nm"] == 1.5
    # 5 periods in [0, 1): jumps at t = 0.1, 0.2, ..., 0.9, each of 3 N m
    assert math.isclose(m["torque_tv_nm"], 9 * 3.0)


def test_edge_cases():
    assert math.isnan(rms(np.array([])))
    assert total_variation(np.array([2.0])) == 0.0
    assert total_variation(np.array([0.0, 1.0, -1.0])) == 3.0
