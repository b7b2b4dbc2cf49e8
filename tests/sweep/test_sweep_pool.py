"""Designs scored on the sweep engine (``correction.design`` and EnginePool, what ``tdcflc
tune`` and reproduce's held-out frontier run on): the same floats as a direct run, every run
in the store once, a rerun that runs nothing."""

from __future__ import annotations

import json
import math

import pytest

from tdcflc.errors import ParameterError, SimulationError
from tdcflc.study import tuning
from tdcflc.study.families import families
from tdcflc.study.scoring import RunJob, run_job, score_designs
from tdcflc.sweep import ResultStore, parse_spec
from tdcflc.sweep import rows as W
from tdcflc.sweep import runs as R
from tdcflc.sweep.pool import EnginePool, tune_spec

FAMILY_NAMES = ("tdc-ivf", "tdc-tsm", "tdc-flc")  # the built-in families, registration order

PRESET, SETTING = "paper-ankle", "mbar-model"


def _designs() -> list[tuple[str, dict | None]]:
    """Plain TDC and one PSO start point of each family (the FLC's whole shape and rules)."""
    fams = families()
    return [("tdc", None)] + [(c, fams[c].from_vector(fams[c].starts(2)[1])) for c in FAMILY_NAMES]


def _jobs(designs, seeds, quick=True) -> list[RunJob]:
    return [
        RunJob(PRESET, SETTING, c, None if d is None else json.dumps(d, sort_keys=True), s, quick)
        for c, d in designs
        for s in seeds
    ]


@pytest.mark.slow
def test_engine_scores_equal_direct_runs_bit_for_bit_and_a_rerun_runs_nothing(tmp_path):
    jobs = _jobs(_designs(), (1000, 1001))
    jobs.append(jobs[3])  # a job met twice is run once and scored twice
    direct = [run_job(j) for j in jobs]
    with EnginePool(tmp_path / "s", executor="serial") as pool:
        got = pool.map(jobs)
    assert got == direct  # RunScore: status, RMS and TV, the same bits
    assert all(s.complete and s.rms_rad > 0 and s.tv_nm > 0 for s in got)
    table = ResultStore(tmp_path / "s").table()
    assert table.num_rows == len(jobs) - 1 == len(set(table.column("key").to_pylist()))
    designs = table.column(R.DESIGN).to_pylist()
    assert designs.count(None) == 2  # plain TDC: no design
    flc = next(json.loads(d) for d, c in zip(designs, table.column("controller").to_pylist(),
                                              strict=True) if c == "tdc-flc")  # fmt: skip
    assert flc == _designs()[3][1]  # the whole design is in the row, as it ran
    for c in ("correction.ivf_gain", "correction.s_scale_rad_s"):
        assert set(table.column(c).to_pylist()) == {None}  # the design says it, not these
    finished = sorted(table.column("finished_utc").to_pylist())
    with EnginePool(tmp_path / "s", executor="serial") as pool:
        again = pool.map(jobs)
    assert again == direct
    table2 = ResultStore(tmp_path / "s").table()
    assert table2.num_rows == table.num_rows  # nothing ran again
    assert sorted(table2.column("finished_utc").to_pylist()) == finished


@pytest.mark.slow
def test_score_designs_on_the_engine_orders_scores_by_design_and_seed(tmp_path):
    designs = _designs()[:3]
    with EnginePool(tmp_path / "s", executor="serial") as pool:
        scored = score_designs(pool, PRESET, SETTING, designs, (1001, 1000), quick=True)
    for (c, d), (sc, statuses) in zip(designs, scored, strict=True):
        assert statuses == ["complete", "complete"] and sc.label == c and sc.params == d
        ref = [run_job(j) for j in _jobs([(c, d)], (1001, 1000))]
        assert list(sc.rms_rad) == [r.rms_rad for r in ref]
        assert list(sc.tv_nm) == [r.tv_nm for r in ref]


def test_a_run_that_raises_stops_the_batch_and_stays_an_error_on_rerun(tmp_path, monkeypatch):
    def broken(run, **_):
        raise RuntimeError("injected fault")

    jobs = _jobs(_designs()[:2], (1000, 1001))  # TDC's batch, then TDC-IVF's
    monkeypatch.setattr(W, "simulate_run", broken)
    with (
        EnginePool(tmp_path / "s", executor="serial") as pool,
        pytest.raises(
            SimulationError, match=r"2 runs raised; first: tdc on seed 1000 .*injected fault"
        ),
    ):
        pool.map(jobs)
    monkeypatch.undo()
    # the first batch's rows are stored, and the batch after it never started
    t = ResultStore(tmp_path / "s").table(["status", "controller"])
    assert t.column("status").to_pylist() == ["error"] * 2
    assert set(t.column("controller").to_pylist()) == {"tdc"}
    with (  # its rows are stored: a rerun does not pass an error off as a failed design
        EnginePool(tmp_path / "s", executor="serial") as pool,
        pytest.raises(SimulationError, match="injected fault"),
    ):
        pool.map(jobs)


def test_a_design_in_a_spec_is_json_text_validated_before_any_run(tmp_path):
    text = """
name = "ivf-designs"
preset = "paper-ankle"
settings = ["mbar-model"]
controllers = ["tdc", "tdc-ivf"]
seeds = [0]
quick = true
[grid]
"correction.design" = ['{"ivf_gain": 300.0}', '{ "ivf_gain" : 3e2 }', { ivf_gain = 30.0 }]
"""
    with pytest.raises(ParameterError, match="repeats a value"):  # the same design, spelled twice
        parse_spec(text)
    spec = parse_spec(text.replace("3e2", "1e3"))  # JSON text, or a TOML table
    assert spec == parse_spec(text.replace("'{ \"ivf_gain\" : 3e2 }'", "{ ivf_gain = 1e3 }"))
    runs = spec.expand()
    assert sorted(r.controller for r in runs) == ["tdc", "tdc-ivf", "tdc-ivf", "tdc-ivf"]
    for bad, message in (
        ("'{\"ivf_gain\": 300.0'", "not valid JSON"),
        ("'[300.0]'", "non-empty table of its fields"),
        ("{ ivf_gain = 300.0, gamma = 1.0 }", "unknown fields \\['gamma'\\]"),
        ("'{\"ivf_gain\": -1.0}'", "ivf_gain must be finite and >= 0"),
        ("'{\"gamma\": 1.0}'", "unknown fields \\['gamma'\\]"),
    ):
        with pytest.raises(ParameterError, match=message):
            parse_spec(text.split("[grid]")[0] + f'[grid]\n"correction.design" = {bad}\n').expand()
    with pytest.raises(ParameterError, match="cannot be set with it"):
        R.resolve(PRESET, SETTING, "tdc-ivf", 0, {R.DESIGN: '{"ivf_gain": 1.0}',
                                                  "correction.ivf_gain": 2.0})  # fmt: skip


def test_a_design_row_is_the_same_run_as_the_design_file_and_the_registry_would_make():
    """{"ivf_gain": g} as a whole design runs what correction.ivf_gain = g runs: the same
    numbers under another key."""
    a = W.execute(R.resolve(PRESET, SETTING, "tdc-ivf", 3, {R.DESIGN: {"ivf_gain": 250.0}},
                            quick=True))  # fmt: skip
    b = W.execute(R.resolve(PRESET, SETTING, "tdc-ivf", 3, {"correction.ivf_gain": 250.0},
                            quick=True))  # fmt: skip
    assert a["key"] != b["key"] and a["status"] == b["status"] == "complete"
    for k, v in a.items():
        if k.startswith("metric."):
            assert v == b[k] and math.isfinite(v), k


def test_the_shipped_tune_spec_is_what_tune_searches():
    spec = tune_spec()
    assert spec.presets == ("paper-ankle",) and spec.settings == ("mbar-model",)
    assert spec.controllers == ("tdc", *FAMILY_NAMES)
    assert spec.seeds == tuning.TRAIN_SEEDS == tuning.FULL_BUDGET.seeds
    import inspect

    defaults = inspect.signature(tuning.tune).parameters
    assert (defaults["preset"].default, defaults["setting"].default) == (PRESET, SETTING)


def test_a_store_of_designs_reports_each_design_by_its_digest(tmp_path):
    import hashlib

    from tdcflc.sweep.report import write_report

    designs = [("tdc", None), ("tdc-ivf", {"ivf_gain": 100.0}), ("tdc-ivf", {"ivf_gain": 400.0})]
    with EnginePool(tmp_path / "s", executor="serial") as pool:
        pool.map(_jobs(designs, (1000, 1001)))
    out = write_report(tmp_path / "s")
    text = (out / "report.md").read_text()
    for d in designs[1:]:
        digest = hashlib.sha256(json.dumps(d[1], sort_keys=True).encode()).hexdigest()[:8]
        assert text.count(f"design {digest}") == 2, digest  # its means row and its paired row
    assert "Swept parameters: `correction.design`" in text
    assert (out / "frontier.png").is_file()
    assert not list(out.glob("*_vs_correction.design.png"))  # no axis for a design


def test_a_run_of_an_earlier_spec_of_the_session_is_not_run_again_before_it_is_written(tmp_path):
    """tune's quick section scores plain TDC on seed 1000, its full section again within the
    same batch: one run, one row."""
    ran = []
    with EnginePool(tmp_path / "s", executor="serial") as pool:
        # no batch is written by time (a cold numba cache makes the first run slower than
        # the 10 s of the default), so both runs wait for the session's end
        pool.session.batch_seconds = 1e9
        session_run = pool.session.run

        def counting(spec, **kw):
            o = session_run(spec, **kw)
            ran.append(o.n_ran)
            return o

        pool.session.run = counting
        first = pool.map(_jobs([("tdc", None)], (1000,)))
        both = pool.map(_jobs([("tdc", None)], (1000, 1001)))
        assert pool.session._pending  # nothing written yet: both runs wait for the batch
    assert ran == [1, 1] and both[0] == first[0]
    assert ResultStore(tmp_path / "s").table(["key"]).num_rows == 2
