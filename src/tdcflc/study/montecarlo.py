"""Monte Carlo summaries: one run's summary and the results.json entries over runs.

:func:`run_task` runs one (preset, setting, controller, seed) and returns its small summary
(status, failure, metrics, plant health, CoP margin); :func:`summarize` turns such summaries into
the ``{preset: {setting: {controller: entry}}}`` entries of results.json. ``tdcflc reproduce``
runs its Monte Carlo on the sweep engine (:mod:`tdcflc.sweep`, docs/sweep.md) and summarizes the
store's rows with this same :func:`summarize` (:func:`tdcflc.sweep.summary.summarize_rows`, which
a test checks against :func:`run_task` of the same runs, bit for bit); the process pool that ran
the tasks here before is gone with it.
"""

from __future__ import annotations

import statistics
from collections.abc import Iterable
from dataclasses import dataclass

from tdcflc.sim.balance import cop_support_margin
from tdcflc.sim.health import summarize_health
from tdcflc.sim.metrics import aggregate
from tdcflc.study import experiments as ex
from tdcflc.study.robots import DARWIN, RobotRef


@dataclass(frozen=True)
class Task:
    """One run: (preset, setting, controller, seed), quick or not."""

    preset: str
    setting: str
    controller: str
    seed: int
    quick: bool = False
    robot: RobotRef = DARWIN
    """The robot of the run (default our DARWIN)."""


def run_task(task: Task) -> dict:
    """Run one task (the preset's shipped set-up, its default designs) and return its summary
    (JSON-able)."""
    prep = ex.prepare(task.preset, task.quick, task.robot)
    r = ex.run_case(prep, task.setting, task.controller, task.seed, log="summary")
    out = {
        "preset": task.preset,
        "setting": task.setting,
        "controller": task.controller,
        "seed": task.seed,
        "status": r.status,
        "failure": r.failure.to_json(task.seed) if r.failure else None,
        "real_time_factor": r.real_time_factor,
        "simulated_s": r.n_done * r.dt_s,
        "metrics": r.metrics(prep.preset.test_joints) if r.complete else None,
        "health": r.health,
        "cop": None,
    }
    if prep.preset.features.cop and r.complete:
        st = prep.preset.setting(task.setting)
        out["cop"] = cop_support_margin(prep.model_by_limit[st.torque_limit_nm], r)
    return out


def summarize(runs: Iterable[dict]) -> dict[str, dict[str, dict[str, dict]]]:
    """``{preset: {setting: {controller: entry}}}`` with the results.json controller entry:
    n_runs, n_complete, n_fell, n_diverged, failures, real_time_factor (median), joints
    (mean/std over complete runs, or None), health (the plant-health figures over every run,
    :func:`tdcflc.sim.health.summarize_health`), plus cop (whole-body: worst margin over runs)."""
    groups: dict[tuple[str, str, str], list[dict]] = {}
    for r in runs:
        groups.setdefault((r["preset"], r["setting"], r["controller"]), []).append(r)
    out: dict = {}
    for (p, s, c), rs in groups.items():
        complete = [r for r in rs if r["status"] == "complete"]
        entry = {
            "n_runs": len(rs),
            "n_complete": len(complete),
            "n_fell": sum(r["status"] == "fell" for r in rs),
            "n_diverged": sum(r["status"] == "diverged" for r in rs),
            "failures": [r["failure"] for r in rs if r["failure"]],
            "real_time_factor": float(statistics.median(r["real_time_factor"] for r in rs)),
            "joints": aggregate([r["metrics"] for r in complete]),
            "health": summarize_health([r.get("health") for r in rs]),
        }
        cops = [r["cop"] for r in complete if r.get("cop")]
        if cops:
            entry["cop"] = {
                "min_margin_m": min(c["min_margin_m"] for c in cops),
                "fraction_inside_min": min(c["fraction_inside"] for c in cops),
            }
        out.setdefault(p, {}).setdefault(s, {})[c] = entry
    return out
