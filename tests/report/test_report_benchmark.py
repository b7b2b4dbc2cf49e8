"""The benchmark's summary, report and figure from results made on a stand-in pool (scores
from a formula, no simulation): every table and verdict follows from the intervals, the
carry-over is labelled as such, and bad input is refused by name."""

import math

import pytest

from tdcflc.errors import ParameterError
from tdcflc.report.benchmark import markdown, readme_section, verdict, verdicts
from tdcflc.report.benchmark_summary import check_summary, summarize
from tdcflc.study.benchmark import BenchmarkBudget, carry_over, run_benchmark
from tdcflc.study.scoring import RunScore
from tdcflc.study.tuning import TuneBudget


class _Pool:
    """RMS = g 0.01 x^-2 at TV = 100 x (x in [1, 4) from the design's hash), g = 0.8 for the
    FLC in the main setting and 1.0 (no advantage) in the limited one; seed noise 5 %."""

    jobs = 1

    def map(self, jobs, bar=None):
        import hashlib

        out = []
        for j in jobs:
            x = 1.0
            if j.design_json is not None:
                h = hashlib.sha256(f"{j.controller}{j.design_json}".encode()).digest()
                x = 1.0 + 3.0 * int.from_bytes(h[:4], "little") / 2**32
            g = 0.8 if j.controller == "tdc-flc" and j.setting == "mbar-model" else 1.0
            noise = math.exp(0.05 * math.sin(7.0 * j.seed))
            out.append(RunScore("complete", g * 0.01 * x**-2 * noise, 100.0 * x))
        return out


@pytest.fixture(scope="module")
def summary():
    tune = TuneBudget(seeds=(1000, 1001), tv_levels=(1.3, 2.2), particles=4, iterations=2)
    budget = BenchmarkBudget(repeats=2, tune=tune, seeds=tuple(range(2000, 2008)), n_boot=200)
    fams = ("tdc-ivf", "tdc-flc")
    main = run_benchmark(_Pool(), budget=budget, families=fams, progress=False)
    limit = carry_over(_Pool(), main, "mbar-model-limit6", progress=False)
    health = {"tdc-flc": {"stance_loaded_fraction": {"mean": 0.99, "min": 0.95}, "n_runs": 8}}
    return summarize([main, limit], [health, None], command="tdcflc benchmark-report x")


def test_the_summary_keeps_both_settings_with_both_intervals_and_no_per_seed_values(summary):
    check_summary(summary)
    main, limit = summary["settings"]
    assert (main["setting"], limit["setting"]) == ("mbar-model", "mbar-model-limit6")
    assert main["carried_over_from"] is None
    assert limit["carried_over_from"]["setting"] == "mbar-model"
    for block in summary["settings"]:
        for e in block["comparison"]["matched_tv"]:
            assert e["uncertainty_sources"] == ["heldout_seeds", "tuning_repeats"]
            assert "ci_seeds_only" in e
        for reps in block["frontier"].values():
            for rep in reps:  # (TV / TDC's, mean RMS [mrad]) by increasing TV
                assert [p[0] for p in rep] == sorted(p[0] for p in rep)
    assert "rms_rad" not in str(summary["settings"][0]["frontier"])


def test_the_verdicts_follow_the_intervals(summary):
    assert verdict({"r": 0.9, "ci": [0.85, 0.95]}, "r") == "better"
    assert verdict({"r": 1.1, "ci": [1.05, 1.2]}, "r") == "worse"
    assert verdict({"r": 1.0, "ci": [0.95, 1.05]}, "r") == "not distinguishable"
    assert verdict({"r": None, "ci": None}, "r") == "undefined"
    v = verdicts(summary)
    # the formula's FLC is 0.8x at every TV in the main setting, equal in the limited one
    assert "better" in v[0] and "worse" not in v[0]
    assert "under `mbar-model-limit6`" in v[1] and "better at" not in v[1]


def test_the_report_and_the_readme_section_carry_the_numbers(summary):
    md = markdown(summary)
    assert "## What survives" in md and "carried over from `mbar-model`" in md
    assert "Plainly: over the whole TV range TDC-FLC is better than TDC-IVF." in md
    gap = summary["settings"][0]["comparison"]["integrated_gap"][0]
    assert f"{gap['gap_ratio']:.3f} [{gap['ci'][0]:.3f}, {gap['ci'][1]:.3f}]" in md
    assert "0.990 / 0.950" in md  # the health given for the main setting's FLC
    sec = readme_section(summary)
    assert "tdcflc benchmark-report x" in sec and "torque limited" in sec


def test_the_figure_has_one_panel_per_setting(summary):
    from tdcflc.report.benchmark_figures import benchmark_frontier_figure

    fig = benchmark_frontier_figure(summary)
    assert len(fig.axes) == 2
    with pytest.raises(ParameterError, match="at least one setting"):
        benchmark_frontier_figure({"settings": []})


def test_summarize_refuses_what_it_cannot_summarize(summary):
    with pytest.raises(ParameterError, match="at least one"):
        summarize([])
    with pytest.raises(ParameterError, match="not a tdcflc benchmark result"):
        summarize([{"schema": "x"}])
    with pytest.raises(ParameterError, match="not a tdcflc benchmark summary"):
        check_summary({"schema": "x"})


def test_the_report_reads_the_studys_result_schema():
    from tdcflc.report.benchmark_summary import RESULT_SCHEMA
    from tdcflc.study.benchmark import SCHEMA

    assert RESULT_SCHEMA == SCHEMA


def test_the_reproduce_report_points_to_the_shipped_benchmark_for_our_darwin_only():
    from tdcflc.report.benchmark import benchmark_pointer, shipped_summary

    shipped = shipped_summary()
    assert shipped is not None and shipped["preset"] == "paper-ankle"
    run = {"robot": {"name": "darwin"}, "experiments": {"paper-ankle": {}},
           "frontier": {"seeds": list(range(20))}}  # fmt: skip
    lines = benchmark_pointer(run)
    assert lines[0] == "## The benchmark (shipped with the package)"
    assert any(line.startswith("- TDC-FLC against TDC-IVF") for line in lines)
    assert benchmark_pointer({**run, "robot": {"name": "op3"}}) == []
    assert benchmark_pointer({**run, "experiments": {"whole-body": {}}}) == []
