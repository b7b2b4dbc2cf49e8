"""Property tests (hypothesis): range, batch == pointwise, symmetry, the sign condition."""

from __future__ import annotations

import numpy as np
from fuzzy_testlib import random_fis
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tdcflc.fuzzy import paper_fis

PAPER = paper_fis("paper")
SIGN = paper_fis("sign-consistent")
finite = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(arrays(np.float64, st.tuples(st.integers(1, 40), st.just(2)), elements=finite))
def test_outputs_inside_output_range_and_batch_equals_pointwise(x):
    for fis in (PAPER, SIGN):
        y = fis.evaluate(x)
        assert y.shape == (len(x),)
        lo, hi = fis.outputs[0].range
        assert np.all((y >= lo) & (y <= hi))
        # VL/VH peaks sit at the range ends, so the centroid stays strictly inside
        assert np.all((y > lo) & (y < hi))
        pointwise = np.array([fis.evaluate(p) for p in x])
        np.testing.assert_array_equal(y, pointwise)
        ev = fis.evaluator()
        out = np.empty(len(x))
        ev(np.ascontiguousarray(x), out)
        np.testing.assert_array_equal(out, y)


@settings(max_examples=80, deadline=None, derandomize=True)
@given(st.floats(-1.0, 1.0))
def test_sign_consistent_fis_is_odd_symmetric_about_med_on_the_err_axis(e):
    """u(-e, 0) = 1 - u(e, 0): MED = 0.5 is the zero of the correction."""
    y = SIGN.evaluate(np.array([[e, 0.0], [-e, 0.0]]))
    assert abs((y[0] - 0.5) + (y[1] - 0.5)) < 1e-12


@settings(max_examples=80, deadline=None, derandomize=True)
@given(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0))
def test_sign_consistent_fis_satisfies_the_sign_condition(e, d):
    """fuzzy(s) = -(u - MED): s * fuzzy(s) >= 0 everywhere for the sign-consistent rule base."""
    u = SIGN.evaluate([e, d])
    assert -e * (u - 0.5) >= -1e-12


def test_printed_rule_base_breaks_the_sign_condition_in_pm_only():
    """The printed R16-R18 (PM -> HIGH, VH, VH) give u > MED for err in PM at every derr:
    measured on a grid, the violation is confined to err in [0.25, 0.625] (PM's support up to
    the PM/PB crossover), it covers err = 0.5 at every derr, and the wrong-sign output reaches
    u - MED = +0.417 (5/12)."""
    e = np.linspace(-1, 1, 2001)
    d = np.linspace(-1, 1, 41)
    E, D = np.meshgrid(e, d)
    u = PAPER.evaluate(np.column_stack([E.ravel(), D.ravel()])).reshape(E.shape)
    bad = (-E * (u - 0.5)) < -1e-12
    e_bad = E[bad]
    assert e_bad.min() >= 0.25 and e_bad.max() <= 0.625
    assert (u[bad] - 0.5).max() > 0.41
    assert bad[:, np.abs(e - 0.5) < 1e-9].all()  # at err = 0.5 it fails for every derr


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["centroid", "bisector", "mom", "som", "lom"]),
    st.sampled_from(["max", "sum", "probor"]),
    st.sampled_from(["exact", "matlab"]),
)
def test_random_fis_outputs_inside_range_and_batch_equals_pointwise(seed, defuzz, agg, sampling):
    rng = np.random.default_rng(seed)
    fis = random_fis(rng, defuzzification=defuzz, aggregation=agg, sampling=sampling)
    x = np.column_stack([rng.uniform(v.range[0] - 0.5, v.range[1] + 0.5, 12) for v in fis.inputs])
    y = fis.evaluate(x)
    lo, hi = fis.outputs[0].range
    assert np.all(np.isfinite(y)) and np.all((y >= lo - 1e-12) & (y <= hi + 1e-12))
    np.testing.assert_array_equal(y, [fis.evaluate(p) for p in x])
