"""The engine against scikit-fuzzy: the paper's FIS (ControlSystemSimulation) and random FIS
(low-level membership + defuzz), every operator choice, to 1e-6."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fuzzy_testlib import random_fis, skfuzzy_control, skfuzzy_reference, universe

from tdcflc.fuzzy import paper_fis


def _skfuzzy_ctrl(fis, x):
    """The paper FIS rebuilt in skfuzzy.control, universes containing every breakpoint."""
    from skfuzzy import control as ctrl

    unis = (*(universe(v, 401) for v in fis.inputs), universe(fis.outputs[0], 4001))
    sim = ctrl.ControlSystemSimulation(skfuzzy_control(fis, unis, defuzzify_method="centroid"))
    sim.input[fis.inputs[0].name] = x[:, 0]
    sim.input[fis.inputs[1].name] = x[:, 1]
    sim.compute()
    return np.asarray(sim.output[fis.outputs[0].name])


@pytest.mark.parametrize("rules", ["paper", "sign-consistent"])
def test_paper_fis_matches_skfuzzy_control(rules):
    fis = paper_fis(rules)
    rng = np.random.default_rng(11)
    grid = np.array([(e, d) for e in np.linspace(-1, 1, 21) for d in np.linspace(-1, 1, 5)])
    x = np.vstack([grid, rng.uniform(-1, 1, (200, 2))])
    np.testing.assert_allclose(fis.evaluate(x), _skfuzzy_ctrl(fis, x), rtol=0, atol=1e-6)


def test_paper_fis_exact_values():
    """Hand-computed centroids: a single fired set, and the reference's err = .25, .5, .75 row."""
    fis = paper_fis("paper")
    # err = 0, derr = 0 fires only Z,ZE -> MED (a full triangle centred at 0.5)
    assert fis.evaluate([0.0, 0.0]) == pytest.approx(0.5, abs=1e-15)
    # err = -0.5, derr = 0: NM,ZE -> VH only; VH on [0.75, 1] clipped by the range: centroid of
    # the rising ramp 0.75..1 = 0.75 + 2/3 * 0.25
    assert fis.evaluate([-0.5, 0.0]) == pytest.approx(0.75 + 0.25 * 2 / 3, abs=1e-15)
    # err = +0.5 (PM), derr = 0: the printed rules give VH as well (the sign problem)
    assert fis.evaluate([0.5, 0.0]) == pytest.approx(0.75 + 0.25 * 2 / 3, abs=1e-15)
    assert paper_fis("sign-consistent").evaluate([0.5, 0.0]) == pytest.approx(0.25 / 3, abs=1e-15)
    # err = 0.25 (PS), derr = 0 -> LOW, a full triangle at 0.25
    assert fis.evaluate([0.25, 0.0]) == pytest.approx(0.25, abs=1e-15)


@pytest.mark.slow
def test_fifty_random_fis_match_skfuzzy():
    rng = np.random.default_rng(2026)
    worst = 0.0
    for _ in range(50):
        fis = random_fis(rng)
        x = np.column_stack([rng.uniform(*v.range, 6) for v in fis.inputs])
        ref = skfuzzy_reference(fis, x)
        worst = max(worst, float(np.abs(fis.evaluate(x) - ref).max()))
    assert worst < 1e-6


@pytest.mark.parametrize(
    "ops",
    [
        {"and_method": "prod", "or_method": "probor"},
        {"implication": "prod"},
        {"aggregation": "sum"},
        {"aggregation": "probor"},
        {"implication": "prod", "aggregation": "probor", "and_method": "prod"},
    ],
)
def test_operator_choices_match_skfuzzy(ops):
    rng = np.random.default_rng(7)
    for _ in range(4):
        fis = random_fis(rng, **ops)
        x = np.column_stack([rng.uniform(*v.range, 4) for v in fis.inputs])
        np.testing.assert_allclose(fis.evaluate(x), skfuzzy_reference(fis, x), rtol=0, atol=1e-6)


@pytest.mark.parametrize("method", ["bisector", "mom", "som", "lom"])
def test_other_defuzzifiers_match_skfuzzy(method):
    """Sampled references are exact to about one sample step h for these methods."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        fis = random_fis(rng, defuzzification=method)
        x = np.column_stack([rng.uniform(*v.range, 4) for v in fis.inputs])
        h = np.ptp(fis.outputs[0].range) / 20000  # sample step
        ref = skfuzzy_reference(fis, x, uniform_out=method == "mom")
        np.testing.assert_allclose(fis.evaluate(x), ref, rtol=0, atol=2 * h)


def test_paper_fis_bisector_exact_on_a_single_triangle():
    fis = replace(paper_fis(), defuzzification="bisector")
    assert fis.evaluate([0.0, 0.0]) == pytest.approx(0.5, abs=1e-15)
    # VH clipped to [0.75, 1]: rising ramp, half area at 0.75 + 0.25 / sqrt(2)
    assert fis.evaluate([-0.5, 0.0]) == pytest.approx(0.75 + 0.25 / np.sqrt(2), abs=1e-14)


def test_defuzzifiers_exact_on_a_clipped_plateau():
    """err = -0.625, derr = 0: NB = NM = 0.5 fire VH at 0.5, so the set is min(0.5, 4 (y - 0.75))
    on [0.75, 1]: a ramp to 0.875, then a plateau. Hand-computed values."""
    x = [-0.625, 0.0]
    expected = {
        "som": 0.875,
        "lom": 1.0,
        "mom": 0.9375,
        "bisector": 0.90625,  # half the area 0.09375 is reached 0.03125 into the plateau
        "centroid": (0.078125 / 3 + 0.05859375) / 0.09375,
    }
    for method, value in expected.items():
        got = replace(paper_fis(), defuzzification=method).evaluate(x)
        assert got == pytest.approx(value, abs=1e-15), method
