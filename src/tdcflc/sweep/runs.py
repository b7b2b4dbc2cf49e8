"""The one place where the sweep engine touches the experiments (:mod:`tdcflc.study.experiments`).

Everything else in :mod:`tdcflc.sweep` sees only what this module offers:

- :data:`PARAMETERS`, the parameters a sweep may set (``controller.kp``, ``correction.gain``,
  ``disturbance.noise_power``, ``mbar.scale``, ``sim.control_dt_s`` ...), each with its type, unit
  and the controllers it acts on;
- :class:`RunSpec`, one run (preset, setting, controller, seed, quick, parameter overrides) and
  :func:`resolve`, which applies the overrides to the preset (validating them with the
  dataclasses' own checks) and gives every parameter's resolved value and the run's key;
- :func:`apply_overrides`, the overrides applied to a preset and its options (the worker's
  side, :mod:`tdcflc.sweep.rows`, builds and runs a RunSpec with it and flattens the result
  into one row).

A parameter the controller does not use (``correction.ivf_gain`` for ``tdc``; the PD baseline's
gains for the TDC family) is left out of that run's configuration (its column is null): plain TDC
then runs once per seed, not once per correction gain. ``tests/sweep/test_sweep_runs.py`` checks
on real runs that leaving it out changes no number.

The parameter table is in :mod:`tdcflc.sweep.params`, where a run's correction design comes
from in :mod:`tdcflc.sweep.designs`; what is left is the one bridge from a run's parameters to a
preset.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from tdcflc import __version__
from tdcflc.control import CorrectionDesign, controller_names
from tdcflc.control.plugins import check_plugins
from tdcflc.errors import ParameterError, TdcflcError, check_choice, check_positive
from tdcflc.sim.disturbances import JointDisturbance
from tdcflc.study import experiments as ex
from tdcflc.study.robots import DARWIN, RobotRef
from tdcflc.sweep.designs import (
    check_design,
    design_source,
    design_text,
    file_design_objects,
    file_designs,
    file_families,
    plugin_module,
    run_design,
    uses_design_file,
)
from tdcflc.sweep.params import (
    CRITERIA_DOC,
    DESIGN,
    DISTURBANCE_DOC,
    PARAMETER_NAMES,
    PARAMETERS,
    SLOPE,
    canonical_name,
)

PRESET_NAMES = ex.PRESET_NAMES

__all__ = [  # the design resolution lives in tdcflc.sweep.designs; these names stay here too
    "check_design",
    "design_source",
    "design_text",
    "file_design_objects",
    "file_designs",
    "file_families",
    "plugin_module",
    "run_design",
    "uses_design_file",
]


def controllers() -> tuple[str, ...]:
    """The registered controllers (:func:`tdcflc.control.controller_names`, read when asked: a
    controller registered later is valid too)."""
    return controller_names()


def setting_names(preset: str, robot=DARWIN, *, reproduce: bool = False) -> tuple[str, ...]:
    """The settings of ``preset`` (``reproduce``: only those ``tdcflc reproduce`` runs, what a
    spec's ``settings = "all"`` means)."""
    return tuple(
        s.name for s in ex.get_preset(preset, robot).settings if s.reproduce or not reproduce
    )


def setting_controllers(preset: str, setting: str, robot=DARWIN) -> tuple[str, ...]:
    """The controllers a setting of ``preset`` runs (its own list, else every registered one)."""
    return tuple(ex.get_preset(preset, robot).setting(setting).controller_list())


# --------------------------------------------------------------------------- one run
@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: what the worker needs to rebuild it (small, picklable)."""

    preset: str
    setting: str
    controller: str
    seed: int
    quick: bool
    overrides: tuple[tuple[str, object], ...]
    """(parameter, value) pairs, sorted by name, parameters the controller ignores left out."""
    key: str
    """sha256 of the run's full configuration (:func:`run_key`)."""
    values: tuple[tuple[str, object], ...]
    """Every parameter's resolved value (None where it does not act), in PARAMETERS order."""
    plugins: tuple[str, ...] = ()
    """Modules the worker imports before the run (:mod:`tdcflc.control.plugins`): the spec's
    ``plugins`` and the module that registered the run's controller, when it is not tdcflc's."""
    robot: RobotRef = DARWIN
    """The robot the run is of (the spec's ``robot``; in the key unless our DARWIN)."""


@dataclass(frozen=True)
class Resolved:
    """A run's configuration: the preset and options after the overrides."""

    preset: object
    options: object
    mbar_scale: float
    design: str | None = None
    """``correction.design``: the family's whole design (canonical JSON text), or None."""
    fields: Mapping[str, float] = dataclasses.field(default_factory=lambda: MappingProxyType({}))
    """The ``correction.<field>`` values (``slope_per_s`` included), by field."""


def _uniform(values: list):
    return values[0] if values and all(v == values[0] for v in values) else None


def apply_overrides(preset, options, ov: Mapping[str, object]) -> Resolved:
    """The preset and SimOptions with the overrides ``ov`` applied (their validators run)."""
    changes: dict = {}
    for name, field in (
        ("controller.kp", "kp"),
        ("controller.kd", "kd"),
        ("controller.leak_hz", "leak_hz"),
        ("controller.reset_s_on_support_change", "reset_s_on_support_change"),
        ("mbar.margin", "mbar_margin"),
        ("robot.torque_limit_nm", "model_torque_limit_nm"),
    ):
        if name in ov:
            changes[field] = ov[name]
    if "pd.kp_nm_rad" in ov or "pd.kd_nm_s_rad" in ov:
        kp, kd = preset.pd_gains if preset.pd_gains is not None else (None, None)
        kp, kd = ov.get("pd.kp_nm_rad", kp), ov.get("pd.kd_nm_s_rad", kd)
        if kp is None or kd is None:
            raise ParameterError(
                f"preset {preset.name!r} has no PD baseline gains: set both pd.kp_nm_rad and "
                "pd.kd_nm_s_rad"
            )
        changes["pd_gains"] = (float(kp), float(kd))
    fields = {
        k[len("correction.") :]: v
        for k, v in ov.items()
        if k.startswith("correction.") and k != DESIGN
    }
    dist = {k[len("disturbance.") :]: v for k, v in ov.items() if k.startswith("disturbance.")}
    if dist:
        changes["disturbances"] = MappingProxyType(
            {
                j: JointDisturbance(**{**d.to_json(), **dist}) if j in preset.test_joints else d
                for j, d in preset.disturbances.items()
            }
            | {
                j: JointDisturbance(**dist)
                for j in preset.test_joints
                if j not in preset.disturbances
            }
        )
    servo = {k[len("servo.") :]: v for k, v in ov.items() if k.startswith("servo.")}
    if servo:
        changes["servo"] = dataclasses.replace(preset.servo, **servo)
    new_preset = dataclasses.replace(preset, **changes) if changes else preset
    opt: dict = {}
    if "sim.duration_s" in ov:
        opt["duration_s"] = ov["sim.duration_s"]
    if "sim.control_dt_s" in ov:
        opt["control_dt_s"] = ov["sim.control_dt_s"]
    crit = {
        k[len("sim.") :]: v
        for k, v in ov.items()
        if k.startswith("sim.") and k[len("sim.") :] in CRITERIA_DOC
    }
    if crit:
        opt["criteria"] = dataclasses.replace(options.criteria, **crit)
    if "sim.max_abs_error_rad" in ov:
        new_preset = dataclasses.replace(
            new_preset, failure_max_error_rad=ov["sim.max_abs_error_rad"]
        )
    new_options = dataclasses.replace(options, **opt) if opt else options
    scale = float(ov.get("mbar.scale", 1.0))
    if not (math.isfinite(scale) and scale > 0):
        raise ParameterError(f"mbar.scale must be finite and > 0, got {scale!r}")
    return Resolved(new_preset, new_options, scale, ov.get(DESIGN), MappingProxyType(fields))


def _design_values(r: Resolved, controller: str) -> dict:
    """The ``correction.*`` values of a run: the fields of its design (``correction.design``:
    the text only; the design file's unchanged: none, the file is in the base hash)."""
    design, source = run_design(r.preset, controller, r)
    out: dict[str, object] = {DESIGN: r.design}
    if design is None or source in (DESIGN, "design-file"):
        return out
    d = dataclasses.asdict(design) if isinstance(design, CorrectionDesign) else design.to_json()
    for k, v in d.items():
        if f"correction.{k}" in PARAMETERS and isinstance(v, int | float):
            out[f"correction.{k}"] = v
    if {"gain", "u_scale_rad_s2", "s_scale_rad_s"} <= set(d):
        out[SLOPE] = d["gain"] * d["u_scale_rad_s2"] / d["s_scale_rad_s"]
    return out


def _values(r: Resolved, controller: str) -> tuple[tuple[str, object], ...]:
    """Every parameter's resolved value for ``controller`` (None where it does not act)."""
    p, o = r.preset, r.options
    design = _design_values(r, controller)
    dists = [p.disturbances[j] for j in p.test_joints if j in p.disturbances]
    pd = p.pd_gains if p.pd_gains is not None else (None, None)
    v: dict[str, object] = {
        "controller.kp": p.kp,
        "controller.kd": p.kd,
        "controller.leak_hz": p.leak_hz,
        "controller.reset_s_on_support_change": p.reset_s_on_support_change,
        "pd.kp_nm_rad": pd[0],
        "pd.kd_nm_s_rad": pd[1],
        **{n: design.get(n) for n in PARAMETERS if n.startswith("correction.")},
        **{f"disturbance.{f}": _uniform([getattr(d, f) for d in dists]) for f in DISTURBANCE_DOC},
        "mbar.scale": r.mbar_scale,
        "mbar.margin": p.mbar_margin,
        "servo.kp_nm_rad": p.servo.kp_nm_rad,
        "servo.kd_nm_s_rad": p.servo.kd_nm_s_rad,
        "servo.inertia_ff_kg_m2": p.servo.inertia_ff_kg_m2,
        "robot.torque_limit_nm": p.model_torque_limit_nm,
        "sim.duration_s": o.duration_s,
        "sim.control_dt_s": o.control_dt_s,
        **{f"sim.{f}": getattr(o.criteria, f) for f in CRITERIA_DOC},
    }
    out = []
    for name, param in PARAMETERS.items():
        x = v[name] if param.acts_on(controller) else None
        if x is not None and param.kind is not str:
            x = bool(x) if param.kind is bool else float(x)
        out.append((name, x))
    return tuple(out)


@functools.lru_cache(maxsize=16)
def preset_base(preset: str, quick: bool, robot: RobotRef = DARWIN):
    """(preset, options, sha256 of both as JSON) of an unmodified preset on ``robot``: no model
    is built (the robot's model is compiled to read its names, once per process)."""
    p = ex.get_preset(preset, robot)
    options = ex.preset_options(p, quick)  # those prepare() builds, without the model
    pj = p.to_json()
    # the list of registered controllers is not the run's configuration: registering one more
    # must not change every key (the run's own controller is in the key)
    pj.pop("controllers", None)
    config = {"preset": pj, "options": options.to_json()}
    if p.design_file is not None:  # the designs its runs use by default are in the key too
        config["design_file"] = file_designs(p.design_file)
    if not robot.is_default:  # our DARWIN's keys are those of before robots were values
        r = robot.load()
        config["robot"] = {
            "name": r.name,
            "model_sha256": r.model_sha256,
            "disturbance_scaling": robot.disturbance_scaling,
        }
    text = json.dumps(config, sort_keys=True)
    return p, options, hashlib.sha256(text.encode()).hexdigest()


def _typed(name: str, value) -> object:
    kind = PARAMETERS[name].kind
    if kind is str:
        return design_text(f"parameter {name}", value)
    ok = (
        isinstance(value, bool)
        if kind is bool
        else (isinstance(value, int | float) and not isinstance(value, bool))
    )
    if not ok:
        want = "true or false" if kind is bool else "a number"
        raise ParameterError(f"parameter {name} must be {want}, got {value!r}")
    bound = PARAMETERS[name].bound
    if bound is not None:
        check_positive(f"parameter {name}", value, allow_zero=bound == ">=0")
    return kind(value)


def run_key(base_hash: str, setting: str, controller: str, seed: int, values) -> str:
    """sha256 of the run's full configuration: the package version, the unmodified preset and
    options (``base_hash``), the setting, controller, seed and every parameter's resolved value
    (those the controller ignores are None)."""
    text = json.dumps(
        [__version__, base_hash, setting, controller, int(seed), list(values)],
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class Cell:
    """The overrides of one grid cell as one controller sees them, resolved."""

    overrides: tuple[tuple[str, object], ...]
    values: tuple[tuple[str, object], ...]
    base_hash: str


def resolve_cell(
    preset: str,
    controller: str,
    overrides: Mapping[str, object],
    *,
    quick: bool = False,
    robot: RobotRef = DARWIN,
) -> Cell:
    """Validate ``overrides`` for ``controller`` on ``preset`` and resolve every parameter
    (ParameterError / LookupNameError naming the parameter and what is valid)."""
    check_choice("preset", preset, PRESET_NAMES)
    check_choice("controller", controller, controller_names(benchmark=True))
    overrides = {canonical_name(k): v for k, v in overrides.items()}
    for name in overrides:
        check_choice("parameter", name, PARAMETER_NAMES)
    kept = {k: _typed(k, v) for k, v in overrides.items() if PARAMETERS[k].acts_on(controller)}
    base, options, base_hash = preset_base(preset, bool(quick), robot)
    if DESIGN in kept:
        others = sorted(k for k in kept if k.startswith("correction.") and k != DESIGN)
        if others:
            raise ParameterError(
                f"{DESIGN} sets {controller}'s whole design; {', '.join(others)} cannot be set "
                "with it (put those fields in the design)"
            )
    try:
        if DESIGN in kept:
            check_design(controller, kept[DESIGN], base)
        resolved = apply_overrides(base, options, kept)
        run_design(resolved.preset, controller, resolved)  # the design's own checks
    except TdcflcError as exc:
        shown = ", ".join(f"{k} = {v!r}" for k, v in sorted(kept.items()))
        raise ParameterError(f"{exc} (parameters: {shown})") from None
    values = _values(resolved, controller)
    return Cell(tuple(sorted(kept.items())), values, base_hash)


def make_run(
    cell: Cell,
    preset: str,
    setting: str,
    controller: str,
    seed: int,
    quick: bool,
    plugins: tuple[str, ...] = (),
    robot: RobotRef = DARWIN,
):
    """The RunSpec of ``cell`` under ``setting`` and ``seed``; ``plugins``: the modules the
    worker imports first (the controller's own module is added when it is not tdcflc's);
    ``robot``: the robot the cell was resolved on."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    own = plugin_module(controller)
    plugins = check_plugins("plugins", plugins)
    if own is not None and own not in plugins:
        plugins = (*plugins, own)
    return RunSpec(
        preset=preset,
        setting=setting,
        controller=controller,
        seed=int(seed),
        quick=bool(quick),
        overrides=cell.overrides,
        key=run_key(cell.base_hash, setting, controller, seed, cell.values),
        values=cell.values,
        plugins=plugins,
        robot=robot,
    )


def resolve(
    preset: str,
    setting: str,
    controller: str,
    seed: int,
    overrides: Mapping[str, object],
    *,
    quick: bool = False,
    robot: RobotRef = DARWIN,
) -> RunSpec:
    """The RunSpec of one run; the overrides are validated (ParameterError naming them)."""
    check_choice("preset", preset, PRESET_NAMES)
    check_choice(f"setting of preset {preset!r}", setting, setting_names(preset, robot))
    cell = resolve_cell(preset, controller, overrides, quick=quick, robot=robot)
    return make_run(cell, preset, setting, controller, seed, quick, robot=robot)
