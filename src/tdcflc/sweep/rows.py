"""A sweep's run on a worker: build it from its :class:`~tdcflc.sweep.runs.RunSpec`, simulate it
with :func:`tdcflc.study.experiments.run_case` and flatten the result into one row.

- :func:`execute` (and :func:`execute_many`, several runs in one Dask task): the row of a run;
  a run's own exception becomes a row with status ``"error"`` and a traceback summary, and a
  worker whose package differs from the client's (:func:`identity`: version and a fingerprint
  of the sources) returns a ``"refused"`` row, which stops the sweep;
- :func:`simulate_run`: the run's SimResult and its Prepared set-up (what :func:`execute`
  flattens; tests and reproduce's logged runs use it);
- :func:`flatten`: the row's columns from a SimResult (status, failure, metrics of every test
  joint, M-bar, plant health, CoP for the whole-body walk).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import os
import socket
import time
import traceback
from collections.abc import Callable, Mapping
from pathlib import Path

from tdcflc import __version__
from tdcflc.control.plugins import import_plugins
from tdcflc.study import experiments as ex
from tdcflc.study.families import object_factory
from tdcflc.study.robots import DARWIN, trajectory_for
from tdcflc.sweep.params import PARAMETERS
from tdcflc.sweep.runs import RunSpec, apply_overrides, design_source, preset_base, run_design


@functools.lru_cache(maxsize=8)
def _prepared(preset: str, quick: bool, prepare_overrides: tuple, robot=DARWIN) -> ex.Prepared:
    """The shared set-up of a preset on ``robot`` (cached per worker process)."""
    if not prepare_overrides:
        return ex.prepare(preset, quick, robot)
    base, options, _ = preset_base(preset, quick, robot)
    modified = apply_overrides(base, options, dict(prepare_overrides)).preset
    traj = trajectory_for(modified.trajectory, robot.load())
    return ex.prepare_with(modified, traj, quick=quick)


def _scaled_factory(base: Callable[..., object], scale: float) -> Callable[..., object]:
    def factory(name, n, *, mbar, **kw):
        return base(name, n, mbar=mbar * scale, **kw)

    return factory


def simulate_run(run: RunSpec, *, log: str = "full"):
    """Build and simulate ``run``; returns (SimResult, Prepared of the run). ``log``: the
    run's ``SimOptions.log`` (``"summary"``: no whole logs, the row's figures counted as it
    ran; ``"full"``: every tick's, for figures)."""
    ov = dict(run.overrides)
    prep_ov = tuple((k, v) for k, v in run.overrides if PARAMETERS[k].prepare)
    prep = _prepared(run.preset, run.quick, prep_ov, run.robot)
    rest = {k: v for k, v in ov.items() if k not in dict(prep_ov)}
    r = apply_overrides(prep.preset, prep.options, rest)
    prep = dataclasses.replace(prep, preset=r.preset, options=r.options)
    # the preset's own designs (its design file's, as run_case uses them by default), or the
    # run's: its whole design (correction.design), or the file's or registry's design with the
    # run's correction.<field> values over it (run_design)
    own = not any(k.startswith("correction.") for k in ov)  # run_case's default factory
    if own:
        base = ex.preset_factory(r.preset)
    else:
        design, _ = run_design(r.preset, run.controller, r)
        base = object_factory(run.controller, design)
    if r.mbar_scale != 1.0:
        factory = _scaled_factory(base, r.mbar_scale)
    else:  # run_case's default (the preset's factory) when it is the run's
        factory = None if own else base
    return ex.run_case(prep, run.setting, run.controller, run.seed, factory=factory, log=log), prep


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """sha256 (16 hex) of the installed package's Python sources: two installs of the same
    version with different code have different fingerprints."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def identity() -> dict:
    """What a worker reports to the client before any run: version, code, where it runs."""
    return {
        "version": __version__,
        "code": code_fingerprint(),
        "host": socket.gethostname(),
        "pid": os.getpid(),
    }


def _flat(prefix: str, obj, out: dict) -> None:
    """Nested dicts of numbers, bools and strings as ``prefix.key`` columns."""
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            _flat(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(obj, bool) or obj is None or isinstance(obj, str):
        out[prefix] = obj
    elif isinstance(obj, int | float) or hasattr(obj, "__float__"):
        out[prefix] = float(obj)
    # lists, arrays, objects: not a summary figure; left out


RESULT_KEYS_USED = ("status", "failure", "joints", "config", "real_time_factor")
"""Keys of ``SimResult.to_json`` that :func:`flatten` maps to named columns; any other key (a
plant-health dict, new figures) becomes ``<key>.<subkey>`` columns by itself."""


def flatten(result, prep) -> dict:
    """One row of figures from a SimResult: status, failure, metrics of every test joint
    (complete runs only: a failed run is never averaged), M-bar, and every other summary figure
    the result offers (``to_json`` keys, and a ``health`` dict or method when there is one)."""
    joints = prep.preset.test_joints
    js = result.to_json(joints)
    f = js.get("failure") or {}
    row: dict = {
        "status": js["status"],
        "failure.kind": f.get("kind"),
        "failure.time_s": None if f.get("time_s") is None else float(f["time_s"]),
        "failure.joint": f.get("joint"),
        "failure.reason": f.get("reason"),
        "mbar.alpha": float(prep.mbar_alpha),
        "mbar.rho": float(prep.mbar_rho),
        "real_time_factor": float(js["real_time_factor"]),
    }
    for j, m in js["joints"].items():
        for name, v in m.items():
            row[f"metric.{j}.{name}"] = float(v) if result.complete else None
    extra: dict = {}
    for k, v in js.items():
        if k not in RESULT_KEYS_USED:
            _flat(k, v, extra)
    health = getattr(result, "health", None)
    if callable(health):
        health = health()
    if isinstance(health, Mapping):
        _flat("health", health, extra)
        # the targets missed, a list: one string (comma-separated, "" for none; not null, so a
        # row whose run has health figures says so even when every figure is null)
        extra["health.failed_targets"] = ",".join(health.get("failed_targets") or ())
    row.update({k: v for k, v in extra.items() if k not in row})
    if prep.preset.features.cop and result.complete:  # as results.json's Monte Carlo
        from tdcflc.sim.balance import cop_support_margin

        st = prep.preset.setting(result.config.get("setting", prep.preset.settings[0].name))
        _flat("cop", cop_support_margin(prep.model_by_limit[st.torque_limit_nm], result), row)
    return row


def _traceback_summary(exc: BaseException, frames: int = 6) -> str:
    """The exception and its last frames, paths relative to the package (the same on every
    machine, so error rows are identical wherever they ran)."""
    root = str(Path(__file__).resolve().parents[2])
    lines = []
    for fr in traceback.extract_tb(exc.__traceback__)[-frames:]:
        path = fr.filename[len(root) + 1 :] if fr.filename.startswith(root) else fr.filename
        lines.append(f"{path}:{fr.lineno} in {fr.name}")
    lines.append(traceback.format_exception_only(type(exc), exc)[-1].strip())
    return "\n".join(lines)[-4000:]


def execute_many(runs, expected: Mapping[str, str] | None = None) -> list[dict]:
    """:func:`execute` of each run, in order (one Dask task may hold several runs); a refused
    first row ends it (the worker is not the client's package)."""
    rows = []
    for run in runs:
        rows.append(execute(run, expected))
        if rows[-1]["status"] == "refused":
            break
    return rows


def row_head(run: RunSpec, me: Mapping[str, object]) -> dict:
    """The columns of a row that say which run it is and what ran it (``me``: an identity)."""
    return {
        "key": run.key,
        "preset": run.preset,
        "setting": run.setting,
        "controller": run.controller,
        "seed": run.seed,
        "quick": run.quick,
        **dict(run.values),
        "design.source": design_source(
            run.preset, run.controller, run.overrides, None if run.robot.is_default else run.robot
        ),
        **({} if run.robot.is_default else {"robot": run.robot.column()}),
        "version": me["version"],
        "code": me["code"],
        "worker": f"{me['host']}:{me['pid']}",
    }


def execute(run: RunSpec, expected: Mapping[str, str] | None = None) -> dict:
    """Run ``run`` and return its row; runs on a worker. Never raises for the run's own faults:
    an exception becomes a row with status ``"error"`` and a traceback summary. A worker whose
    package differs from ``expected`` (the client's :func:`identity`) returns a row with status
    ``"refused"``, which stops the sweep. The run keeps the summary log only (its row's
    figures counted as it ran; the same numbers, docs/sim.md "The summary log")."""
    return execute_keeping(run, expected, log="summary")[0]


def execute_keeping(run: RunSpec, expected: Mapping[str, str] | None = None, *, log: str = "full"):
    """:func:`execute`, and the run's whole :class:`~tdcflc.sim.result.SimResult` (its logs;
    None when it raised or was refused): ``(row, result)``. For a caller that needs a run's
    logs and its row (``tdcflc reproduce``'s figures), without simulating it twice."""
    import_plugins(run.plugins, where=f"plugins of run {run.key[:12]}")
    me = identity()
    row = row_head(run, me)
    if expected is not None and (
        expected.get("version") != me["version"] or expected.get("code") != me["code"]
    ):
        row["status"] = "refused"
        return row, None
    t0 = time.perf_counter()
    result = None
    try:
        result, prep = simulate_run(run, log=log)
        row.update(flatten(result, prep))
        row["simulated_s"] = float(result.n_done * result.dt_s)
    except Exception as exc:  # the run's own fault: a row, and the sweep goes on
        result = None
        row["status"] = "error"
        row["error.type"] = type(exc).__name__
        row["error.message"] = str(exc)[:2000]
        row["error.traceback"] = _traceback_summary(exc)
    row["wall_time_s"] = time.perf_counter() - t0
    row["finished_utc"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    return row, result
