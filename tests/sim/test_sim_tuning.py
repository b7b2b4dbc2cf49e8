"""The correction design: grid search on training seeds under the chattering budget."""

import itertools
import math

import pytest

from tdcflc.errors import ParameterError
from tdcflc.sim import tuning


@pytest.mark.slow
def test_tune_keeps_the_best_admissible_candidate(monkeypatch):
    monkeypatch.setitem(tuning.GRIDS, "tdc-ivf", [{"ivf_gain": g} for g in (10, 100, 1000)])
    res = tuning.tune(controllers=("tdc-ivf",), seeds=(1000,), jobs=2, progress=False)
    rows = res["table"]
    assert [r["params"]["ivf_gain"] for r in rows] == [10, 100, 1000]
    admissible = [r for r in rows if r["admissible"]]
    assert admissible and all(r["tv_ratio"] <= 1.2 for r in admissible)
    best = min(admissible, key=lambda r: r["rms_ratio"])
    assert res["chosen"]["tdc-ivf"] == best
    # more gain, less error, more chattering: the frontier the budget cuts
    ok = [r for r in rows if r["all_complete"]]
    assert all(a["rms_ratio"] > b["rms_ratio"] for a, b in itertools.pairwise(ok))
    assert all(a["tv_ratio"] < b["tv_ratio"] for a, b in itertools.pairwise(ok))
    assert math.isfinite(res["tdc"]["rms_rad"])
    assert tuning.chosen_design(res).ivf_gain == best["params"]["ivf_gain"]


def test_tune_refuses_bad_input():
    with pytest.raises(ParameterError, match="tv_budget"):
        tuning.tune(tv_budget=0.0)
    with pytest.raises(ParameterError, match="no grid"):
        tuning.tune(controllers=("pd",))
    with pytest.raises(ParameterError, match="seeds"):
        tuning.tune(seeds=())
