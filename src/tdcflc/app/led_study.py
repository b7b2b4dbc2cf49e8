"""``tdcflc reproduce``'s led scenarios: the presets whose features declare a led scenario
(:class:`tdcflc.study.preset_types.LedScenario`, ``partner-tango``), run through
:mod:`tdcflc.tango` (the study does not import it; the app imports both).

Each (controller, leader seed) is one :func:`tdcflc.tango.scenario.run_tango` of the scenario's
duration; the runs go to ``jobs`` worker processes, the figure run (the figure controller's
first seed) stays in this process, since its logs draw the figure. The experiment's JSON has
the shape of the Monte Carlo's (``config``, ``seeds``, one setting ``led`` whose controllers
hold the study's per-joint metrics and the plant's health, judged by the body weight) plus
``led``: per controller the follower's lag, intent accuracy, interaction force, falls and the
worst joint's error (docs/results-format.md, docs/tango.md).
"""

from __future__ import annotations

import dataclasses
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from tdcflc.sim.health import HealthTargets, summarize_health
from tdcflc.tango.scenario import TangoConfig, TangoResult, run_tango


def _run(args) -> dict:
    """One run's summary (in a worker)."""
    robot_ref, controller, seed, duration_s = args
    return _summary(
        run_tango(
            robot_ref.load(), TangoConfig(duration_s=duration_s, controller=controller), seed=seed
        )
    )


def _summary(result: TangoResult) -> dict:
    s = result.summary()
    s["real_time_factor"] = s["duration_s"] / s["wall_s"] if s["wall_s"] > 0 else None
    s["mbar"] = [float(x) for x in result.mbar]
    return s


def run_led(preset, *, quick: bool, jobs: int = 1):
    """The runs of led preset ``preset`` (a :class:`~tdcflc.study.preset_types.LedPreset`):
    (the experiment's JSON, the figure run's :class:`~tdcflc.tango.scenario.TangoResult`)."""
    led = preset.features.led
    seeds, duration_s = led.runs(quick)
    robot = preset.robot.load()
    fig_key = (led.figure_controller, seeds[0])
    config = TangoConfig(duration_s=duration_s, controller=fig_key[0])
    figure_run = run_tango(robot, config, seed=fig_key[1])
    rows = {fig_key: _summary(figure_run)}
    todo = [(c, s) for c in led.controllers for s in seeds if (c, s) != fig_key]
    args = [(preset.robot, c, s, duration_s) for c, s in todo]
    if jobs > 1 and len(args) > 1:
        with ProcessPoolExecutor(max_workers=min(jobs, len(args))) as pool:
            got = list(pool.map(_run, args))
    else:
        got = [_run(a) for a in args]
    rows.update(dict(zip(todo, got, strict=True)))
    return experiment_json(preset, rows, seeds, duration_s, quick, figure_run), figure_run


def _stats(vals) -> dict:
    v = np.asarray([x for x in vals if x is not None and math.isfinite(x)], dtype=float)
    if not v.size:
        return {"mean": None, "std": None}
    return {"mean": float(v.mean()), "std": float(v.std())}


def controller_summary(runs: list[dict], joints) -> dict:
    """The Monte Carlo's per-controller summary of a led preset's runs of one controller."""
    fell = [r["fell"] for r in runs if r["fell"] is not None]
    done = [r for r in runs if r["fell"] is None]
    return {
        "n_runs": len(runs),
        "n_complete": len(runs) - len(fell),
        "n_fell": len(fell),
        "n_diverged": 0,
        "failures": [{"seed": r["seed"], **r["fell"]} for r in runs if r["fell"] is not None],
        "real_time_factor": float(np.median([r["real_time_factor"] or 0.0 for r in runs])),
        # over the complete runs only, as the Monte Carlo's (docs/results-format.md)
        "joints": {
            j: {k: _stats(r["joints"][j][k] for r in done) for k in done[0]["joints"][j]}
            for j in joints
        }
        if done
        else None,
        "health": summarize_health([r["health"] for r in runs]),
    }


def led_summary(runs: list[dict]) -> dict:
    """The follower's numbers over one controller's runs (docs/tango.md, "Measures"): the
    leads pooled over the runs."""
    lags = np.asarray([x for r in runs for x in r["lag_s"]], dtype=float)
    ok = lags[np.isfinite(lags)]
    judged = sum(r["leads_judged"] for r in runs)
    right = sum(round(r["intent_accuracy"] * r["leads_judged"]) for r in runs if judged)
    return {
        "runs": len(runs),
        "falls": sum(r["fell"] is not None for r in runs),
        "leads_judged": judged,
        "step_leads": sum(r["step_leads"] for r in runs),
        "steps_taken": sum(r["steps_taken"] for r in runs),
        "intent_accuracy": right / judged if judged else None,
        "wrong": [f"seed {r['seed']}: {w}" for r in runs for w in r["wrong"]],
        "lag_median_s": float(np.median(ok)) if ok.size else None,
        "lag_p90_s": float(np.percentile(ok, 90)) if ok.size else None,
        "lag_s": [round(float(x), 4) for x in lags],
        "interaction_force_rms_n": float(np.mean([r["interaction_force_rms_n"] for r in runs])),
        "largest_lead_n": max(r["largest_lead_n"] for r in runs),
        "joint_rms_max_rad": max(r["joint_rms_max_rad"] for r in runs),
        "joint_rms_max_median_rad": float(np.median([r["joint_rms_max_rad"] for r in runs])),
        "planning_wall_max_s": max(r["planning_wall_max_s"] for r in runs),
    }


def experiment_json(preset, rows: dict, seeds, duration_s: float, quick: bool, figure_run) -> dict:
    """``experiments.<name>`` of a led preset from its runs' summaries ``rows``
    ((controller, seed) -> :meth:`TangoResult.summary` with ``real_time_factor`` and ``mbar``)."""
    led = preset.features.led
    setting = preset.settings[0]
    joints = list(preset.test_joints)
    per = {c: [rows[(c, s)] for s in seeds] for c in led.controllers}
    cfg = figure_run.config
    config = preset.to_json()
    config.update(
        {
            "quick": quick,
            "duration_s": duration_s,
            "tango": {
                "leader": dataclasses.asdict(cfg.leader),
                "follower": dataclasses.asdict(cfg.follower),
                "timing": dataclasses.asdict(cfg.timing),
                "sensor_noise_n": cfg.sensor_noise_n,
                "kp": cfg.kp,
                "kd": cfg.kd,
                "leak_hz": cfg.leak_hz,
                "mbar_margin": cfg.mbar_margin,
            },
        }
    )
    first = rows[(led.controllers[0], seeds[0])]
    return {
        "config": config,
        "seeds": list(seeds),
        "settings": {
            setting.name: {
                "description": setting.description,
                "mbar": dict(zip(joints, first["mbar"], strict=True)),
                "torque_limit_nm": setting.torque_limit_nm,
                "coulomb_model": None,
                "noise_sample_time_s": None,
                "controllers": {c: controller_summary(per[c], joints) for c in led.controllers},
            }
        },
        "plant": {
            "targets": HealthTargets().to_json(),
            "nominal": None,
            "constant_reference_joints": [],
        },
        "led": {"controllers": {c: led_summary(per[c]) for c in led.controllers}},
    }
