"""``tdcflc reproduce --quick`` end to end into a temporary folder; it never overwrites."""

import json

import pytest

from tdcflc.app.main import main


@pytest.mark.slow
def test_reproduce_quick_end_to_end_and_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["reproduce", "--quick", "--seeds", "2", "--out", str(out), "--no-progress"]
    assert main(args) == 0
    res = json.loads((out / "results.json").read_text())
    assert res["schema"] == "tdcflc.results/1" and res["quick"] is True
    for key in ("tdcflc_version", "created_utc", "command", "wall_time_s", "messages", "figures"):
        assert key in res
    assert res["provenance"]["mujoco"] and res["provenance"]["cpu"]  # what produced it
    from tdcflc.study.declaration import declaration

    assert res["study"] == json.loads(json.dumps(declaration()))  # the study's declaration
    from tdcflc.report.schema import problems

    assert problems(res) == []  # the results.json contract the report reads
    assert res["failed_stages"] == [], res["messages"]
    ankle = res["experiments"]["paper-ankle"]
    assert ankle["seeds"] == [0, 1]
    assert set(ankle["settings"]) == {
        "mbar-model", "mbar-paper", "mbar-model-limit2.5", "noise-1ms", "noise-100ms", "relay"
    }  # fmt: skip
    entry = ankle["settings"]["mbar-model"]["controllers"]["tdc-flc"]
    assert entry["n_runs"] == 2 and entry["n_complete"] == 2
    rms = entry["joints"]["l_ankle_pitch"]["rms_error_rad"]
    assert rms["mean"] > 0 and set(rms) == {"mean", "std"}
    paper = ankle["settings"]["mbar-paper"]["controllers"]["tdc"]
    assert paper["n_diverged"] == 2 and paper["joints"] is None
    ours = res["paper_comparison"]["ours"]
    assert ours["all_runs_complete"] is True
    assert 0 < ours["ratio"] <= 0.323  # at most the paper's ratio (docs/study.md)
    assert ours["ratio"] == pytest.approx(
        ours["tdc_flc_rms_rad"]["mean"] / ours["tdc_rms_rad"]["mean"], rel=1e-12
    )
    assert (out / "report.md").exists()
    assert (out / "report.html").read_text().startswith("<!DOCTYPE html>")
    # the Monte Carlo ran on the sweep engine: one row a run in RUN/sweep/, not a figure
    from tdcflc.sweep import ResultStore

    n_runs = sum(c["n_runs"] for e in res["experiments"].values() if "led" not in e
                 for st in e["settings"].values() for c in st["controllers"].values())  # fmt: skip
    # the led scenario: its runs through the tango, not the sweep (docs/tango.md)
    led = res["experiments"]["partner-tango"]["led"]["controllers"]
    assert set(led) == {"tdc", "tdc-flc"} and all(c["runs"] == 1 for c in led.values())
    assert res["figures"]["partner_tango"] == "partner_tango.png"
    stored = ResultStore(out / "sweep").table(["key", "quick"]).to_pylist()
    monte_carlo = [r for r in stored if r["quick"]]
    assert len(monte_carlo) == n_runs == 2 * (26 + 7)
    # the held-out frontier's runs are in the same store, each once; plain TDC's on seeds 0-1
    # are the Monte Carlo's mbar-model runs (paper-ankle's quick runs are whole: the same
    # configuration, the same key), read and not run again
    assert len(stored) - len(monte_carlo) == res["frontier"]["runs"] - 2
    assert len({r["key"] for r in stored}) == len(stored)
    assert not any(f.startswith("sweep") for f in res["figures"].values())
    # the summary it ends with: short, no colour off a terminal, from results.json
    lines = capsys.readouterr().out.strip().splitlines()
    assert 5 <= len(lines) <= 15 and "\033[" not in "".join(lines)
    assert lines[-1] == str(out)
    assert any(f"ratio {ours['ratio']:.3g}" in ln and "reproduced" in ln for ln in lines)
    assert f"report: {out / 'report.md'}" in lines
    for name, exp in res["experiments"].items():
        fails = [ln for ln in lines if ln.startswith(f"falls/divergences, {name}:")]
        assert len(fails) == 1
        any_fail = any(
            (c["n_fell"] or 0) + (c["n_diverged"] or 0)
            for st in exp["settings"].values()
            for c in st["controllers"].values()
        )
        assert fails[0].endswith("none") is (not any_fail)
        assert sum(ln.startswith(f"plant health, {name}:") for ln in lines) == 1
    for name in res["figures"].values():
        assert (out / name).exists(), name
    wb = res["experiments"]["whole-body"]["settings"]["mbar-model"]["controllers"]
    assert wb["tdc-flc"]["n_fell"] == 0 and wb["tdc"]["n_fell"] == 0  # both walk the whole walk
    assert wb["tdc-flc"]["n_complete"] == wb["tdc"]["n_complete"] == 2
    assert wb["tdc-flc"]["cop"]["fraction_inside_min"] == 1.0  # CoP inside the support polygon
    assert wb["tdc-flc"]["cop"]["min_margin_m"] > -1e-3
    # a second run into the same folder is refused, and the first one is left intact
    before = (out / "results.json").read_text()
    assert main(args) == 1
    assert "already exists" in capsys.readouterr().err
    assert (out / "results.json").read_text() == before


def _entry(n_runs, n_complete, rms, tv):
    joints = {"l_ankle_pitch": {"rms_error_rad": {"mean": rms, "std": 0.0},
                                "torque_tv_nm": {"mean": tv, "std": 0.0}}}  # fmt: skip
    return {"n_runs": n_runs, "n_complete": n_complete, "joints": joints}


def test_paper_ratio_only_over_the_same_complete_seeds():
    from tdcflc.app.results import paper_comparison as _paper_comparison

    def comparison(flc_complete):
        ctrl = {"tdc": _entry(4, 4, 2.0, 100.0), "tdc-flc": _entry(4, flc_complete, 0.5, 110.0)}
        exp = {"paper-ankle": {"settings": {"mbar-model": {"controllers": ctrl}}}}
        return _paper_comparison(exp)["ours"]

    ok = comparison(4)
    assert ok["ratio"] == 0.25 and ok["tv_ratio"] == 1.1 and ok["all_runs_complete"] is True
    # one TDC-FLC run fell: its mean is over 3 seeds, TDC's over 4; no ratio is claimed
    part = comparison(3)
    assert part["ratio"] is None and part["tv_ratio"] is None
    assert part["all_runs_complete"] is False


def test_a_stage_that_raises_is_recorded_and_the_command_exits_4(tmp_path, monkeypatch, capsys):
    from tdcflc.study import experiments as ex

    def broken(name, quick=False, robot=None):
        raise RuntimeError("boom")

    monkeypatch.setattr(ex, "prepare", broken)
    monkeypatch.setattr("tdcflc.app.led_study.run_led", lambda *a, **k: broken(""))
    monkeypatch.setattr("tdcflc.app.figures.fis_figures", lambda run, figures: None)
    # the engine's workers keep a prepared preset per process (sweep.rows._prepared), and forked
    # workers inherit this process's: an earlier test's would bypass the broken prepare
    from tdcflc.sweep import rows

    rows._prepared.cache_clear()
    out = tmp_path / "run"
    args = ["reproduce", "--quick", "--out", str(out), "--no-progress", "--no-render"]
    assert main(args) == 4
    assert "paper-ankle: set-up" in capsys.readouterr().err
    res = json.loads((out / "results.json").read_text())
    assert res["failed_stages"] == [
        "paper-ankle: set-up", "whole-body: set-up", "partner-tango: led runs",
        "paper-ankle: held-out frontier",
    ]  # fmt: skip
    assert any("boom" in m for m in res["messages"]) and res["experiments"] == {}
    assert (out / "report.md").exists()


@pytest.mark.slow
def test_figures_are_drawn_from_the_monte_carlo_runs_not_simulated_again(tmp_path, monkeypatch):
    from tdcflc.study import experiments as ex

    calls = []
    run_case = ex.run_case

    def counted(*args, **kw):
        calls.append((*args[1:4], kw.get("factory") is None))  # factory: the held-out designs
        return run_case(*args, **kw)

    monkeypatch.setattr(ex, "run_case", counted)
    out = tmp_path / "run"
    args = ["reproduce", "--quick", "--seeds", "1", "--jobs", "1", "--experiment", "paper-ankle",
            "--out", str(out), "--no-progress", "--no-render"]  # fmt: skip
    assert main(args) == 0
    res = json.loads((out / "results.json").read_text())
    n_tasks = sum(c["n_runs"] for s in res["experiments"]["paper-ankle"]["settings"].values()
                  for c in s["controllers"].values())  # fmt: skip
    # 2 settings x 6 controllers + mbar-paper x 5 (no PD) + 3 plant variants x 3: one run per
    # task, none again for the figures
    monte_carlo = [c for c in calls if c[3] and c[2] == 0]  # --seeds 1: seed 0
    assert len(monte_carlo) == n_tasks == 2 * 6 + 5 + 3 * 3
    assert len(set(monte_carlo)) == len(monte_carlo)
    # the held-out frontier (seeds 0-1): all but plain TDC on seed 0, the Monte Carlo's run
    # (the same configuration: read from the store, not run again)
    assert len(calls) - len(monte_carlo) == res["frontier"]["runs"] - 1
    for key in ("fig6_disturbance", "fig7_response_tdc", "fig8_response_tdc_flc", "fig9_torque",
                "mbar_paper_response_tdc"):  # fmt: skip
        assert (out / res["figures"][key]).is_file()


def test_a_run_folder_removed_during_the_run_fails_loudly(tmp_path, monkeypatch, capsys):
    import shutil

    from tdcflc.app import reproduce as rp

    def remove_it(run, figures):
        shutil.rmtree(run.path)  # another process deletes the .partial folder

    monkeypatch.setattr("tdcflc.app.figures.fis_figures", remove_it)
    monkeypatch.setattr(rp, "_monte_carlo", lambda opts, log, run: {})
    out = tmp_path / "run"
    assert main(["reproduce", "--quick", "--out", str(out), "--no-progress"]) == 1
    assert "disappeared" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing looks finished


@pytest.mark.slow
def test_two_runs_into_one_folder_one_completes_the_other_is_refused(tmp_path):
    """Two ``reproduce --quick --overwrite`` started together into one folder
    end with one complete run folder (every file results.json lists is there) and the other run
    refused with a clear message and a non-zero exit."""
    import os
    import subprocess
    import sys

    out = tmp_path / "D"
    cmd = [sys.executable, "-m", "tdcflc", "reproduce", "--quick", "--seeds", "1", "--jobs", "1",
           "--no-render", "--no-progress", "--overwrite", "--out", str(out)]  # fmt: skip
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env) for _ in range(2)]  # fmt: skip
    ends = [(p.wait(timeout=600), *p.communicate()) for p in procs]
    codes = sorted(rc for rc, _, _ in ends)
    assert codes[0] == 0 and codes[1] != 0, ends
    loser = next(err for rc, _, err in ends if rc != 0)
    assert "claimed by another run" in loser and str(out) in loser
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]  # no .partial, no lock left
    res = json.loads((out / "results.json").read_text())
    assert res["failed_stages"] == [] and len(res["figures"]) >= 10
    for name in [*res["figures"].values(), "report.md"]:
        assert (out / name).is_file(), name
