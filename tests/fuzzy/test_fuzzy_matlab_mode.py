"""sampling="matlab" against an independent implementation of MATLAB's evalfis formula (1e-12)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from fuzzy_testlib import matlab_evalfis, random_fis

from tdcflc.fuzzy import paper_fis


@pytest.mark.parametrize("rules", ["paper", "sign-consistent"])
def test_paper_fis_matlab_mode(rules):
    fis = paper_fis(rules)
    rng = np.random.default_rng(5)
    x = np.vstack([rng.uniform(-1.3, 1.3, (400, 2)), [[0.0, 0.0], [1.0, 1.0], [-1.0, 0.5]]])
    ours = replace(fis, sampling="matlab").evaluate(x)
    np.testing.assert_allclose(ours, matlab_evalfis(fis, x), rtol=0, atol=1e-12)


def test_random_fis_matlab_mode_with_other_sample_counts():
    rng = np.random.default_rng(8)
    for k in range(25):
        fis = random_fis(rng)
        n = (101, 201, 37)[k % 3]
        x = np.column_stack(
            [rng.uniform(v.range[0] - 0.2, v.range[1] + 0.2, 30) for v in fis.inputs]
        )
        ours = replace(fis, sampling="matlab", num_sample_points=n).evaluate(x)
        np.testing.assert_allclose(ours, matlab_evalfis(fis, x, n), rtol=0, atol=1e-12)


def test_matlab_mode_differs_from_exact_by_the_known_discretisation():
    """The 101-sample sum is not the centroid: the gap on the paper FIS is of order 1e-3 to 1e-2
    (reference/fuzzy-libraries.md measured up to 7.3e-3)."""
    fis = paper_fis()
    x = np.random.default_rng(0).uniform(-1, 1, (2000, 2))
    gap = np.abs(replace(fis, sampling="matlab").evaluate(x) - fis.evaluate(x)).max()
    assert 1e-3 < gap < 1.5e-2
