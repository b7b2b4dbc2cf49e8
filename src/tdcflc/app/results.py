"""The ``results.json`` dict of ``tdcflc reproduce`` (schema ``tdcflc.results/1``), assembled
from the Monte Carlo summaries and the prepared presets; docs/results-format.md has every key.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Mapping

import numpy as np

from tdcflc import __version__
from tdcflc.files import provenance
from tdcflc.report.schema import PAPER, SCHEMA
from tdcflc.study import experiments as ex
from tdcflc.study.declaration import FIGURE_SETTING, PAPER_JOINT, PAPER_PRESET, declaration
from tdcflc.study.robots import DARWIN, RobotRef


def experiment_json(prepared: ex.Prepared, summary: Mapping, seeds: list[int]) -> dict:
    """``experiments.<name>``: the preset's configuration, the seeds, and per setting its
    description, M-bar, torque limit and the controllers' summaries."""
    p = prepared
    preset = p.preset
    settings = {}
    for s in (s for s in preset.settings if s.reproduce or s.name in summary):
        mbar = p.mbar(s)
        dist = preset.disturbances_for(s.name)
        first = next(iter(dist.values()), None)
        settings[s.name] = {
            "description": s.description,
            "mbar": {j: float(m) for j, m in zip(preset.test_joints, mbar, strict=True)},
            "torque_limit_nm": s.torque_limit_nm,
            "coulomb_model": None if first is None else first.coulomb_model,
            "noise_sample_time_s": None if first is None else first.noise_sample_time_s,
            "controllers": summary.get(s.name, {}),
        }
    config = preset.to_json()
    config.update(
        {
            "quick": p.quick,
            "duration_s": float(p.options.duration_s or p.reference.duration_s),
            "mbar_model_alpha": p.mbar_alpha,
            "mbar_model_rho": p.mbar_rho,
            "mbar_derivation": None
            if p.mbar_derivation is None
            else p.mbar_derivation.to_json(preset.test_joints),
            "simulation": p.options.to_json(),
            "trajectory_meta": _scalar_meta(getattr(p.trajectory, "meta", {})),
        }
    )
    plant = {
        "targets": p.health_targets.to_json(),
        "nominal": _nominal(p.nominal_health),
        "constant_reference_joints": [
            j
            for j in preset.test_joints
            if float(np.ptp(p.reference.q[:, p.reference.column(j)])) < 1e-12
        ],
    }
    return {"config": config, "seeds": list(seeds), "settings": settings, "plant": plant}


def _nominal(h: Mapping | None) -> dict | None:
    """The nominal run's health without its per-joint table (the test joints follow the plan
    there, so their reversal counts are the plan's)."""
    if h is None:
        return None
    return {k: v for k, v in h.items() if k != "joints"}


def _scalar_meta(meta) -> dict:
    """The scalar entries of a trajectory's ``meta`` (its arrays and histories stay out)."""
    out = {}
    for k, v in dict(meta or {}).items():
        if isinstance(v, (str, int, float, bool)) or v is None:
            out[k] = v
    return out


def paper_comparison(experiments: Mapping) -> dict:
    """``paper_comparison``: the paper's numbers and ours (paper-ankle, FIGURE_SETTING)."""
    out: dict = {"paper": dict(PAPER), "ours": None}
    try:
        ctrl = experiments[PAPER_PRESET]["settings"][FIGURE_SETTING]["controllers"]
    except KeyError:
        return out
    # the robot's paper joint (the preset's joint under test; our DARWIN's when not recorded)
    j = (experiments[PAPER_PRESET].get("config") or {}).get("test_joints", [PAPER_JOINT])[0]

    def metric(c, m):
        joints = (ctrl.get(c) or {}).get("joints")
        return None if not joints else joints[j][m]

    def every_run_complete(c) -> bool:
        e = ctrl.get(c) or {}
        return bool(e.get("n_runs")) and e.get("n_complete") == e.get("n_runs")

    # The ratios compare means over the same seeds: when a run of either controller failed, the
    # means would be over different seed sets (and a failed run would drop out), so no ratio.
    paired = every_run_complete("tdc") and every_run_complete("tdc-flc")

    tdc, flc = metric("tdc", "rms_error_rad"), metric("tdc-flc", "rms_error_rad")
    tv_t, tv_f = metric("tdc", "torque_tv_nm"), metric("tdc-flc", "torque_tv_nm")
    ratio = flc["mean"] / tdc["mean"] if paired and tdc["mean"] > 0 else None
    tv_ratio = tv_f["mean"] / tv_t["mean"] if paired and tv_t["mean"] > 0 else None
    out["ours"] = {
        "experiment": PAPER_PRESET,
        "setting": FIGURE_SETTING,
        "joint": j,
        "tdc_rms_rad": tdc,
        "tdc_flc_rms_rad": flc,
        "ratio": ratio,
        "tv_ratio": tv_ratio,
        "all_runs_complete": paired,
        "ivf_rms_rad": metric("tdc-ivf", "rms_error_rad"),
        "tsm_rms_rad": metric("tdc-tsm", "rms_error_rad"),
        "tdc_flc_paper_rms_rad": metric("tdc-flc-paper", "rms_error_rad"),
    }
    return out


def results_dict(
    *,
    command: str,
    quick: bool,
    wall_time_s: float,
    messages: list[str],
    failed_stages: list[str],
    figures: Mapping[str, str],
    experiments: Mapping[str, dict],
    frontier: Mapping | None = None,
    robot: RobotRef = DARWIN,
) -> dict:
    """The whole ``results.json`` dict (``frontier``: the held-out comparison of the
    corrections at matched chattering, :func:`tdcflc.study.heldout.evaluate_heldout`, or None;
    ``robot``: the robot of every run)."""
    return {
        "schema": SCHEMA,
        "tdcflc_version": __version__,
        "provenance": provenance(),
        "robot": robot.to_json(),
        "study": declaration(robot),
        "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "command": command,
        "quick": quick,
        "wall_time_s": wall_time_s,
        "messages": messages,
        "failed_stages": failed_stages,
        "figures": dict(figures),
        "experiments": dict(experiments),
        "paper_comparison": paper_comparison(experiments),
        "frontier": None if frontier is None else dict(frontier),
    }
