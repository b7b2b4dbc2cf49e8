"""Sweep specs: a TOML file (read with ``tomllib``) validated whole before any work.

```toml
name = "ankle-gains"
presets = ["paper-ankle"]          # or preset = "paper-ankle"
settings = ["mbar-model"]          # or "all" (default): every setting reproduce runs
controllers = ["tdc", "tdc-ivf", "tdc-flc"]  # or "all": every registered controller
seeds = { start = 0, count = 10 }  # or a list: [0, 1, 2]
quick = false                      # the presets' --quick duration
baseline = "tdc"                   # paired ratios against this controller (default "tdc")
plugins = ["my_pkg.family"]        # modules that register controllers, imported first (and
                                   # by every worker): docs/control.md "Plugins"

[grid]                             # cartesian product; a scalar is a one-value axis
"controller.kp" = [50.0, 100.0, 200.0]
"correction.gain" = { from = 1.0, to = 4.0, step = 1.0 }
"correction.ivf_gain" = { log10_from = 1.0, log10_to = 3.0, log10_step = 0.5 }

[[points]]                         # single cells, added to the grid's
"controller.kp" = 400.0
"controller.kd" = 40.0

[random]                           # count cells drawn with np.random.default_rng(seed)
count = 20
seed = 7
"disturbance.noise_power" = { log_uniform = [1e-4, 1e-1] }
"controller.kd" = { uniform = [10.0, 40.0] }
```

The cells are the grid's product, then the points, then the random samples (a union: a cell
that appears twice runs once); every cell runs for every preset, setting, controller and seed.
The parameters are :data:`tdcflc.sweep.params.PARAMETERS` (``tdcflc sweep params`` lists them).

Reading (:func:`parse_spec`, :func:`load_spec`) and assembling (:func:`spec_from_dict`) are
here; each value's check is :mod:`tdcflc.sweep.spec_values`. A spec is refused or accepted as a
whole, before any work.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from tdcflc.control.plugins import check_plugins, import_plugins
from tdcflc.errors import FileFormatError, ParameterError
from tdcflc.study.robots import DARWIN, DISTURBANCE_SCALINGS, RobotRef
from tdcflc.sweep import runs as R
from tdcflc.sweep.spec_values import (
    DEFAULT_MAX_RUNS,
    LINEAR_KEYS,
    LOG_KEYS,
    MAX_RUNS_LIMIT,
    RandomSpec,
    axis_values,
    flatten_keys,
    name_list,
    parameter,
    random_spec,
    seed_list,
    show_cell,
    typed_value,
    unknown_name,
    wanted,
)

TOP_KEYS: tuple[str, ...] = (
    "name",
    "description",
    "preset",
    "presets",
    "settings",
    "controllers",
    "seeds",
    "quick",
    "baseline",
    "setting_controllers",
    "max_runs",
    "grid",
    "points",
    "random",
    "plugins",
    "robot",
    "disturbance_scaling",
)


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """A validated sweep: what runs, before anything runs."""

    name: str = "sweep"
    description: str = ""
    presets: tuple[str, ...]
    settings: tuple[str, ...] | None = None
    """None = every setting of each preset."""
    controllers: tuple[str, ...]
    seeds: tuple[int, ...]
    quick: bool = False
    baseline: str | None = None
    setting_controllers: bool = False
    """True: a setting that names its own controllers (the preset's ``controllers`` of that
    setting, as ``tdcflc reproduce`` runs them) runs only those of the spec's."""
    max_runs: int = DEFAULT_MAX_RUNS
    grid: tuple[tuple[str, tuple], ...] = ()
    points: tuple[tuple[tuple[str, object], ...], ...] = ()
    random: RandomSpec | None = None
    source: str = field(default="", compare=False)
    """The TOML text it was read from ("" when built in code)."""
    plugins: tuple[str, ...] = ()
    """Modules imported before validation and by every worker before its runs."""
    robot: RobotRef = DARWIN
    """The robot every run is of (keys ``robot``, a shipped name or a .toml path, and
    ``disturbance_scaling``); default our DARWIN."""

    def settings_of(self, preset: str) -> tuple[str, ...]:
        if self.settings is None:
            return R.setting_names(preset, self.robot, reproduce=True)
        return self.settings

    @property
    def n_cells(self) -> int:
        """Cells before removing repeats: grid product + points + random samples."""
        grid = math.prod(len(v) for _, v in self.grid) if self.grid else 0
        n = grid + len(self.points) + (self.random.count if self.random else 0)
        return n or 1

    @property
    def n_runs(self) -> int:
        """Runs before removing repeats (cells x settings x controllers x seeds; an upper
        bound with ``setting_controllers``)."""
        settings = sum(len(self.settings_of(p)) for p in self.presets)
        return self.n_cells * settings * len(self.controllers) * len(self.seeds)

    def cells(self) -> list[dict]:
        """Every cell's overrides (grid, then points, then random samples), repeats removed."""
        out: list[dict] = []
        if self.grid:
            names = [n for n, _ in self.grid]
            out += [
                dict(zip(names, c, strict=True))
                for c in itertools.product(*dict(self.grid).values())
            ]
        out += [dict(p) for p in self.points]
        if self.random:
            out += self.random.samples()
        if not out:
            out = [{}]
        seen, unique = set(), []
        for c in out:
            k = tuple(sorted(c.items()))
            if k not in seen:
                seen.add(k)
                unique.append(c)
        return unique

    def expand(self) -> list[R.RunSpec]:
        """Every run, validated, one per key (a run ignoring a parameter runs once), in the order
        preset, setting, cell, controller, seed."""
        runs: dict[str, R.RunSpec] = {}
        cells = self.cells()
        for preset in self.presets:
            for i, cell in enumerate(cells):
                for c in self.controllers:
                    try:
                        rc = R.resolve_cell(preset, c, cell, quick=self.quick, robot=self.robot)
                    except ParameterError as exc:
                        raise ParameterError(f"cell {i} ({show_cell(cell)}), {c}: {exc}") from None
                    for s in self.settings_of(preset):
                        if self.setting_controllers and c not in R.setting_controllers(
                            preset, s, self.robot
                        ):
                            continue
                        for seed in self.seeds:
                            r = R.make_run(
                                rc, preset, s, c, seed, self.quick, self.plugins, self.robot
                            )
                            runs.setdefault(r.key, r)
        return list(runs.values())

    def to_json(self) -> dict:
        out = {
            "name": self.name,
            "description": self.description,
            "presets": list(self.presets),
            "settings": None if self.settings is None else list(self.settings),
            "controllers": list(self.controllers),
            "seeds": list(self.seeds),
            "quick": self.quick,
            "baseline": self.baseline,
            "max_runs": self.max_runs,
            "grid": {n: list(v) for n, v in self.grid},
            "points": [dict(p) for p in self.points],
            "random": None
            if self.random is None
            else {
                "count": self.random.count,
                "seed": self.random.seed,
                "distributions": {
                    d.name: {d.kind: list(d.args)} for d in self.random.distributions
                },
            },
        }
        if self.setting_controllers:  # only when set: the digests of other specs unchanged
            out["setting_controllers"] = True
        if self.plugins:  # the same
            out["plugins"] = list(self.plugins)
        if not self.robot.is_default:  # the same
            r = self.robot.load()
            out["robot"] = {
                "given_as": str(self.robot.robot),
                "name": r.name,
                "model_sha256": r.model_sha256,
                "disturbance_scaling": self.robot.disturbance_scaling,
            }
        return out

    @property
    def digest(self) -> str:
        """sha256 (16 hex) of the validated spec (not of its spelling)."""
        text = json.dumps(self.to_json(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def spec_from_dict(d: Mapping, *, source: str = "", robot: RobotRef | None = None) -> SweepSpec:
    """A SweepSpec from the TOML's table; every key and value checked, the size limited.
    ``robot``: the robot of a spec without a ``robot`` key (default our DARWIN)."""
    if not isinstance(d, Mapping):
        raise wanted("the spec", "a table", d)
    for k in d:
        if k not in TOP_KEYS:
            raise unknown_name("key", k, TOP_KEYS)
    plugins = check_plugins("plugins", d.get("plugins", []))
    import_plugins(plugins)  # they register their controllers before anything is validated
    if "preset" in d and "presets" in d:
        raise ParameterError("set either preset or presets, not both")
    if "preset" not in d and "presets" not in d:
        raise ParameterError(
            f"the spec names no preset; add preset = one of {list(R.PRESET_NAMES)}"
        )
    presets = name_list("presets", d.get("presets", d.get("preset")), R.PRESET_NAMES)
    robot = _robot_ref(d, robot)
    settings = d.get("settings", "all")
    if settings == "all":
        settings_t = None
    else:
        valid = sorted({s for p in presets for s in R.setting_names(p, robot)})
        settings_t = name_list("settings", settings, valid)
        for p in presets:
            names = R.setting_names(p, robot)
            for s in settings_t:
                if s not in names:
                    raise unknown_name(f"setting of preset {p!r}:", s, names)
    if "controllers" not in d:
        raise ParameterError(f"the spec names no controllers; valid: {list(R.controllers())}")
    if d["controllers"] == "all":  # every registered controller, in registration order
        controllers = tuple(R.controllers())
    else:
        controllers = name_list("controllers", d["controllers"], R.controllers())
    max_runs = d.get("max_runs", DEFAULT_MAX_RUNS)
    if isinstance(max_runs, bool) or not isinstance(max_runs, int):
        raise wanted("max_runs", f"an integer between 1 and {MAX_RUNS_LIMIT:,}", max_runs)
    if not 1 <= max_runs <= MAX_RUNS_LIMIT:
        raise ParameterError(f"max_runs must be between 1 and {MAX_RUNS_LIMIT:,}, got {max_runs:,}")
    if "seeds" not in d:
        raise ParameterError("the spec names no seeds; add seeds = [0, 1, 2] or { start, count }")
    seeds = seed_list(d["seeds"], max_runs)
    quick = d.get("quick", False)
    if not isinstance(quick, bool):
        raise wanted("quick", "true or false", quick)
    name, description = d.get("name", "sweep"), d.get("description", "")
    for k, v in (("name", name), ("description", description)):
        if not isinstance(v, str):
            raise wanted(k, "a string", v)
    baseline = d.get("baseline", "tdc" if "tdc" in controllers else None)
    if baseline is not None and (not isinstance(baseline, str) or baseline not in controllers):
        raise unknown_name("baseline", str(baseline), controllers)
    setting_controllers = d.get("setting_controllers", False)
    if not isinstance(setting_controllers, bool):
        raise wanted("setting_controllers", "true or false", setting_controllers)

    grid_t = d.get("grid", {})
    if not isinstance(grid_t, dict):
        raise wanted("grid", "a table of parameter = values", grid_t)
    grid = []
    for n, v in flatten_keys(grid_t, LINEAR_KEYS + LOG_KEYS).items():
        p = parameter("grid", n)
        grid.append((p.name, axis_values(f"grid.{n!r}", p, v)))
    points_t = d.get("points", [])
    if not isinstance(points_t, list):
        raise wanted("points", "an array of tables ([[points]])", points_t)
    points = []
    for i, pt in enumerate(points_t):
        if not isinstance(pt, dict) or not pt:
            raise wanted(f"points[{i}]", "a non-empty table of parameter = value", pt)
        flat = flatten_keys(pt, ())
        points.append(
            tuple(
                sorted(
                    (p.name, typed_value(f"points[{i}].{n!r}", p, v))
                    for n, v in flat.items()
                    for p in (parameter(f"points[{i}]", n),)
                )
            )
        )
    random = random_spec(d["random"]) if "random" in d else None
    spec = SweepSpec(
        name=name,
        description=description,
        presets=presets,
        settings=settings_t,
        controllers=controllers,
        seeds=seeds,
        quick=quick,
        baseline=baseline,
        setting_controllers=setting_controllers,
        max_runs=max_runs,
        grid=tuple(grid),
        points=tuple(points),
        random=random,
        source=source,
        plugins=plugins,
        robot=robot,
    )
    check_size(spec)
    return spec


def _robot_ref(d: Mapping, default: RobotRef | None) -> RobotRef:
    """The spec's ``robot`` (a shipped robot's name or a .toml path, relative to the working
    folder) and ``disturbance_scaling``, read before any run (the robot's own errors);
    ``default`` (or our DARWIN) without those keys."""
    if "robot" not in d and "disturbance_scaling" not in d:
        return DARWIN if default is None else default
    robot = d.get("robot", "darwin")
    if not isinstance(robot, str) or not robot:
        raise wanted("robot", "a shipped robot's name or a .toml path", robot)
    scaling = d.get("disturbance_scaling", "absolute")
    if scaling not in DISTURBANCE_SCALINGS:
        raise unknown_name("disturbance_scaling", str(scaling), DISTURBANCE_SCALINGS)
    ref = RobotRef(robot, scaling)
    ref.load()  # a robot that does not load is refused here, with its own message
    return ref


def check_size(spec: SweepSpec) -> None:
    """Refuse a spec with more than ``max_runs`` runs, with the count, before expanding it."""
    if spec.n_runs > spec.max_runs:
        settings = sum(len(spec.settings_of(p)) for p in spec.presets)
        raise ParameterError(
            f"the sweep has {spec.n_runs:,} runs ({spec.n_cells:,} cells x {settings} "
            f"preset-settings x {len(spec.controllers)} controllers x {len(spec.seeds)} seeds), "
            f"more than max_runs = {spec.max_runs:,}; shrink the grid, or raise max_runs in the "
            "spec if that is really meant"
        )


def parse_spec(text: str, *, where: str = "<spec>", robot: RobotRef | None = None) -> SweepSpec:
    """A SweepSpec from TOML text (FileFormatError with the line for a syntax error)."""
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise FileFormatError(f"{where} is not valid TOML: {exc}") from None
    except RecursionError:  # tomllib reads nested arrays and inline tables recursively
        raise FileFormatError(
            f"{where}: arrays or inline tables are nested deeper than the TOML reader can "
            "follow; valid: a spec (a few levels deep, docs/sweep.md)"
        ) from None
    return spec_from_dict(d, source=text, robot=robot)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate the TOML spec at ``path``."""
    p = Path(path)
    if not p.is_file():
        raise ParameterError(f"spec file {str(p)!r} does not exist")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ParameterError(f"cannot read the spec file {str(p)!r}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise FileFormatError(
            f"{p}: line {line}: byte {raw[exc.start]:#04x} is not UTF-8 (at offset "
            f"{exc.start}); valid: a TOML file, which is UTF-8 text"
        ) from None
    return parse_spec(text, where=str(p))
