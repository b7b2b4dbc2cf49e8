"""The cost terms respond to what they measure (so the PSO optimizes the paper's conditions)."""

import numpy as np
import pytest

from tdcflc.gait.cost import GaitProblem, GaitProblemSpec
from tdcflc.gait.parameterization import TangoParams


@pytest.fixture(scope="module")
def problem():
    return GaitProblem(GaitProblemSpec())


def test_default_gait_is_feasible(problem):
    terms, _ = problem.evaluate(TangoParams())
    assert terms.zmp_outside == 0.0 and terms.knee == 0.0 and terms.unreachable == 0.0
    assert terms.min_zmp_margin_m > 0.012


def test_too_little_sway_puts_the_zmp_outside_the_stance_foot(problem):
    terms, _ = problem.evaluate(TangoParams(sway_m=0.015))
    assert terms.min_zmp_margin_m < 0.0  # the CoM is not over the support foot
    assert terms.zmp_outside > 1.0


def test_a_higher_swing_costs_more_foot_tracking(problem):
    low, _ = problem.evaluate(TangoParams(swing_height_m=0.020, swing_delay=0.0))
    high, _ = problem.evaluate(TangoParams(swing_height_m=0.035, swing_delay=0.0))
    assert high.foot > low.foot
    # at the reference height and timing, the error is the coronal one only (a few mm)
    assert low.swing_rms_error_m < 0.005


def test_batch_equals_single_evaluations(problem):
    rng = np.random.default_rng(0)
    lo, hi = problem.bounds[:, 0], problem.bounds[:, 1]
    x = lo + rng.random((5, len(lo))) * (hi - lo)
    np.testing.assert_array_equal(problem(x), [problem.cost(xi) for xi in x])
