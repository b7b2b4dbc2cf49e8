"""The benchmark pipeline end to end on a stand-in pool (scores from a formula, no simulation):
repeats tuned on training seeds only, dense selections, held-out scoring, every comparison entry
naming its uncertainty sources; and the command's budget checks."""

import hashlib
import math

import pytest

from tdcflc.errors import ParameterError
from tdcflc.study.benchmark import BenchmarkBudget, run_benchmark
from tdcflc.study.scoring import RunScore
from tdcflc.study.tuning import TuneBudget


class FormulaPool:
    """RMS = 0.01 x^-2 at TV = 100 x, x in [1, 4) from the design's hash; seed noise 5 %."""

    jobs = 1

    def __init__(self):
        self.seen = []

    def map(self, jobs, bar=None):
        out = []
        for j in jobs:
            self.seen.append(j)
            if j.design_json is None:
                x = 1.0
            else:
                h = hashlib.sha256(f"{j.controller}{j.design_json}".encode()).digest()
                x = 1.0 + 3.0 * int.from_bytes(h[:4], "little") / 2**32
            noise = math.exp(0.05 * math.sin(7.0 * j.seed))
            gain = 0.8 if j.controller == "tdc-flc" else 1.0
            out.append(RunScore("complete", gain * 0.01 * x**-2 * noise, 100.0 * x))
            if bar is not None:
                bar.update()
        return out


@pytest.mark.slow
def test_the_pipeline_tunes_on_training_seeds_and_compares_on_held_out_ones():
    tune = TuneBudget(seeds=(1000, 1001), tv_levels=(1.2, 2.0), particles=4, iterations=2)
    budget = BenchmarkBudget(repeats=2, tune=tune, seeds=tuple(range(2000, 2006)), n_boot=100)
    pool = FormulaPool()
    fams = ("tdc-ivf", "tdc-flc", "tdc-pwl")
    res = run_benchmark(pool, budget=budget, families=fams, progress=False)
    held = {j.seed for j in pool.seen if j.seed >= 2000}
    train = {j.seed for j in pool.seen if j.seed < 2000}
    assert held == set(range(2000, 2006)) and train == {1000, 1001}
    assert res["comparisons"] == [["tdc-flc", "tdc-ivf"], ["tdc-flc", "tdc-pwl"]]
    assert all(n >= 4 for ns in res["selected_per_repeat"].values() for n in ns)
    for key in ("matched_tv", "matched_rms", "integrated_gap"):
        for e in res["comparison"][key]:
            assert e["uncertainty_sources"] == ["heldout_seeds", "tuning_repeats"]
        for e in res["comparison_seeds_only"][key]:
            assert e["uncertainty_sources"] == ["heldout_seeds"]
    gap = res["comparison"]["integrated_gap"][0]
    assert gap["gap_ratio"] == pytest.approx(0.8, rel=0.02)  # the formula's FLC advantage
    assert res["untuned"]["tdc-flc-paper-scales"]["uncertainty_sources"] == ["heldout_seeds"]
    # the PSO seeds differ between repeats: the repeats selected different designs
    r0, r1 = ([d["params"] for d in r] for r in res["heldout"]["tdc-ivf"])
    assert r0 != r1


def test_budget_refusals():
    with pytest.raises(ParameterError, match="training seeds"):
        BenchmarkBudget(seeds=(1000, 1001))
    with pytest.raises(ParameterError, match="repeats"):
        BenchmarkBudget(repeats=0)
    with pytest.raises(ParameterError, match="unknown family"):
        run_benchmark(FormulaPool(), families=("tdc-nope",), progress=False)


def test_the_commands_defaults_are_the_budgets():
    from tdcflc.app import benchmark_cmd as cmd
    from tdcflc.study.benchmark import BENCHMARK_SEEDS, REPEAT_BUDGET

    d = BenchmarkBudget()
    assert (cmd.SEEDS, cmd.FIRST_SEED) == (len(BENCHMARK_SEEDS), BENCHMARK_SEEDS[0])
    assert (cmd.REPEATS, cmd.N_DENSE, cmd.N_BOOT) == (d.repeats, d.n_dense, d.n_boot)
    assert (cmd.PARTICLES, cmd.ITERATIONS) == (REPEAT_BUDGET.particles, REPEAT_BUDGET.iterations)
    assert cmd.TV_LEVELS == REPEAT_BUDGET.tv_levels and d.tune == REPEAT_BUDGET


@pytest.mark.slow
def test_carry_over_scores_the_same_designs_under_another_setting_untuned():
    from tdcflc.study.benchmark import carry_over

    tune = TuneBudget(seeds=(1000,), tv_levels=(1.5,), particles=4, iterations=1)
    budget = BenchmarkBudget(repeats=2, tune=tune, seeds=tuple(range(2000, 2005)), n_boot=100)
    fams = ("tdc-ivf", "tdc-flc")
    src = run_benchmark(FormulaPool(), budget=budget, families=fams, progress=False)
    pool = FormulaPool()
    res = carry_over(pool, src, "mbar-model-limit6", seeds=range(2000, 2003), progress=False)
    # no tuning: every run is a held-out seed, under the new setting, of a source design
    assert {j.seed for j in pool.seen} == {2000, 2001, 2002}
    assert {j.setting for j in pool.seen} == {"mbar-model-limit6"}
    for c in fams:
        got = [[d["params"] for d in r] for r in res["heldout"][c]]
        assert got == [[d["params"] for d in r] for r in src["heldout"][c]]
    assert res["carried_over_from"]["setting"] == "mbar-model"
    assert "not tuned under the limit" in res["carried_over_from"]["note"]
    assert res["wall_time_s"]["tuning"] == 0.0 and res["setting"] == "mbar-model-limit6"
    with pytest.raises(ParameterError, match="source benchmark's own"):
        carry_over(pool, src, "mbar-model", progress=False)
    with pytest.raises(ParameterError, match="not a benchmark result"):
        carry_over(pool, {"schema": "other"}, "mbar-model-limit6", progress=False)


def test_the_command_refuses_a_carry_over_file_that_is_not_a_benchmark(tmp_path, capsys):
    from tdcflc.app.main import main

    bad = tmp_path / "bad.json"
    out = tmp_path / "out.json"
    for text, why in (("[1, 2]", "not a tdcflc benchmark result"),
                      ("{not json", "not a readable JSON file")):  # fmt: skip
        bad.write_text(text)
        argv = ["benchmark", "--carry-over", str(bad), "--out", str(out), "--no-progress"]
        assert main(argv) != 0
        assert why in capsys.readouterr().err
    assert not out.exists()


def test_the_limit_setting_is_declared_for_the_benchmark_and_not_run_by_reproduce():
    from tdcflc.study import experiments as ex
    from tdcflc.study.declaration import BENCHMARK_LIMIT_SETTING
    from tdcflc.sweep.runs import setting_names

    st = ex.get_preset("paper-ankle").setting(BENCHMARK_LIMIT_SETTING)
    assert st.torque_limit_nm == 6.0 and st.mbar == "model" and not st.reproduce
    assert BENCHMARK_LIMIT_SETTING in setting_names("paper-ankle")
    assert BENCHMARK_LIMIT_SETTING not in setting_names("paper-ankle", reproduce=True)


def test_a_carry_over_runs_on_its_sources_robot_only(tmp_path, capsys):
    import json

    from tdcflc.app.main import main

    src = tmp_path / "src.json"
    darwin = {"robot": "darwin", "disturbance_scaling": "absolute"}
    src.write_text(json.dumps({"schema": "tdcflc.benchmark", "preset": "paper-ankle",
                               "robot": darwin}))  # fmt: skip
    out = tmp_path / "out.json"
    argv = ["benchmark", "--carry-over", str(src), "--robot", "op3", "--out", str(out)]
    assert main([*argv, "--no-progress"]) != 0
    assert "valid: the source's robot" in capsys.readouterr().err and not out.exists()
