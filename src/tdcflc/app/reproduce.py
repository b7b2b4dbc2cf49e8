"""``tdcflc reproduce``: the paper's experiment and the whole-body walk, end to end.

Stages:

1. Fig. 2 / 3 (membership functions, control surface) of the paper's FIS;
2. Monte Carlo of ``paper-ankle`` and ``whole-body`` over ``seeds`` noise seeds, every controller
   on the same seeds: a sweep (:mod:`tdcflc.sweep`) of the shipped spec ``reproduce.toml``
   (``reproduce-quick.toml``) on ``jobs`` processes, its store in ``RUN/sweep/``, its rows
   summarized as results.json's entries (:func:`tdcflc.sweep.summary.summarize_rows`); the runs
   the figures show (:func:`tdcflc.app.figures.logged_runs`) are simulated first, here, with
   their logs, and their rows stored, so the sweep skips them; then the led scenarios (a
   preset whose ``features.led`` is set: ``partner-tango``), run through the tango by
   :mod:`tdcflc.app.led_study`, with their figure;
3. the figures from those runs (no simulation again): Fig. 6-9, the paper's M-bar = 1, ZMP
   against CoP, the double-support leg torques, per-joint errors, the PSO convergence, the
   Fig. 10 filmstrip and the walk video;
4. ``results.json`` (schema ``tdcflc.results/1``, docs/results-format.md), ``report.md`` and
   ``report.html`` (report.md as one self-contained page).

Everything goes into a new run folder (``runs/<UTC timestamp>/`` by default), claimed by a lock
for the whole run, written as ``<name>.partial`` and renamed when complete
(:class:`tdcflc.files.RunDir`); an existing folder is never replaced unless ``overwrite``.
A stage that fails is recorded and the others go on (exit code 4), except a lost run folder
(:class:`~tdcflc.errors.RunFolderError`), which ends the run at once.

The command line is :mod:`tdcflc.app.reproduce_cmd` (its arguments; it imports this pipeline only
when it runs). The module is longer than the project's 400-line mark: it is the command's stages
in order,
each a short call of the parts' functions sharing the run folder, the options and the stage log;
the figures and the results assembly are already their own modules (:mod:`tdcflc.app.figures`,
:mod:`tdcflc.app.results`).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path

from tdcflc.app import figures as figs
from tdcflc.app.reproduce_cmd import EXECUTORS, MAX_SEEDS
from tdcflc.app.results import experiment_json, results_dict
from tdcflc.app.summary import cop_line
from tdcflc.control import controller_names
from tdcflc.errors import (
    ParameterError,
    RenderingUnavailableError,
    RunFolderError,
    check_count,
)
from tdcflc.files import PARTIAL_SUFFIX, RunDir
from tdcflc.report.html import write_html_report
from tdcflc.report.markdown import write_report
from tdcflc.study import experiments as ex
from tdcflc.study.preset_names import STUDY_PRESET_NAMES
from tdcflc.sweep.spec import SweepSpec, parse_spec
from tdcflc.sweep.summary import error_rows, summarize_rows

STORE = "sweep"
"""The Monte Carlo's sweep store inside the run folder (``RUN/sweep/``, docs/sweep.md)."""


@dataclass(frozen=True, kw_only=True)
class ReproduceOptions:
    """What ``tdcflc reproduce`` runs."""

    quick: bool = False
    seeds: int | None = None
    """Noise seeds per (setting, controller); default 20, 3 with ``quick``."""
    jobs: int = 2
    executor: str = EXECUTORS[0]
    """Where the Monte Carlo's runs execute with ``jobs`` > 1 (:data:`EXECUTORS`; docs/study.md
    has the measured times); ``jobs == 1`` runs them in this process."""
    out: str | None = None
    """Run folder; default ``runs/<UTC timestamp>``."""
    overwrite: bool = False
    resume: bool = False
    """Continue the unfinished ``<out>.partial`` folder a failed or killed run left: the runs
    its ``sweep/`` store holds are not run again; everything else is made again."""
    progress: bool = True
    render: bool = True
    experiments: tuple[str, ...] = STUDY_PRESET_NAMES
    command: str = "tdcflc reproduce"
    robot: ex.RobotRef = field(default_factory=ex.RobotRef)
    """The robot every run is of, and the disturbance scaling (``--robot``,
    ``--scale-disturbance``)."""

    def __post_init__(self) -> None:
        if self.seeds is not None:
            check_count("seeds", self.seeds, maximum=MAX_SEEDS)
        if int(self.jobs) < 1:
            raise ParameterError(f"jobs must be >= 1, got {self.jobs!r}")
        for e in self.experiments:
            ex.get_preset(e, self.robot)
        if self.executor not in EXECUTORS:
            raise ParameterError(
                f"executor {self.executor!r} is unknown; valid: {', '.join(EXECUTORS)}"
            )

    @property
    def n_seeds(self) -> int:
        return int(self.seeds) if self.seeds is not None else (3 if self.quick else 20)


class _Log:
    def __init__(self, progress: bool) -> None:
        self.messages: list[str] = []
        self.failed: list[str] = []
        """Stages that raised (a bug or a broken environment)."""
        self.progress = progress

    def __call__(self, msg: str) -> None:
        self.messages.append(msg)
        if self.progress:
            print(f"[reproduce] {msg}", file=sys.stderr, flush=True)

    def failure(self, what: str, exc: BaseException) -> None:
        self.failed.append(what)
        self(f"{what}: failed: {traceback.format_exception_only(type(exc), exc)[-1].strip()}")


def _stage(log: _Log, what: str, fn: Callable[[], object]):
    """Run a stage; a failure becomes a message, never a crash (a lost run folder excepted)."""
    try:
        return fn()
    except RunFolderError:
        raise
    except RenderingUnavailableError as exc:
        log(f"{what}: rendering unavailable: {exc}")
    except Exception as exc:  # report, keep going: the command always completes
        log.failure(what, exc)
    return None


@dataclass(frozen=True)
class _Experiment:
    prepared: ex.Prepared
    seeds: list[int]
    summary: dict
    logged: figs.Logged


def reproduce_spec(opts: ReproduceOptions, presets: Sequence[str]) -> SweepSpec:
    """The shipped spec of reproduce's Monte Carlo (``specs/reproduce.toml``, or
    ``reproduce-quick.toml`` with ``quick``) with ``--seeds`` and ``--experiment`` applied:
    ``presets`` (in the order given) and seeds ``0 .. n_seeds - 1``; a controller registered
    besides the built-ins the spec lists runs too (the settings that name theirs excepted)."""
    name = "reproduce-quick.toml" if opts.quick else "reproduce.toml"
    text = (files("tdcflc.sweep") / "specs" / name).read_text(encoding="utf-8")
    spec = parse_spec(text, where=name, robot=opts.robot)
    extra = tuple(c for c in controller_names() if c not in spec.controllers)
    changed = dataclasses.replace(
        spec,
        presets=tuple(presets),
        seeds=tuple(range(opts.n_seeds)),
        controllers=spec.controllers + extra,
        source="",
    )
    return spec if changed == spec else changed


def _executor(opts: ReproduceOptions) -> str:
    return "serial" if opts.jobs == 1 else opts.executor


def _logged_runs(spec: SweepSpec, store_dir: Path, log: _Log) -> dict[str, figs.Logged]:
    """The runs the figures show (:func:`figures.logged_runs`, seed ``FIGURE_SEED``),
    simulated here with their logs; their rows go into the store first, so the sweep skips
    them and nothing is simulated twice (the store keeps no logs)."""
    from tdcflc.sweep import rows as W
    from tdcflc.sweep import runs as R
    from tdcflc.sweep.store import ResultStore

    wanted = [
        (p, setting, c)
        for p in spec.presets
        for setting, c in figs.logged_runs(p, spec.robot)
        if figs.FIGURE_SEED in spec.seeds
    ]
    logged: dict[str, dict] = {p: {} for p in spec.presets}
    with ResultStore(store_dir, write=True) as store:
        stored = store.keys()
        rows = []
        for p, setting, c in wanted:
            run = R.resolve(p, setting, c, figs.FIGURE_SEED, {}, quick=spec.quick, robot=spec.robot)
            row, result = W.execute_keeping(run)
            if result is None:
                log(f"{p}: figure run {setting}/{c} raised: {row.get('error.message')}")
                continue  # its row is not stored: the sweep runs it again and records it
            logged[p][(setting, c)] = result
            if run.key not in stored:
                row["spec"] = spec.digest
                rows.append(row)
        if rows:
            store.write(rows)
    return logged


def _monte_carlo(opts: ReproduceOptions, log: _Log, run: RunDir) -> dict[str, _Experiment]:
    """Every preset's Monte Carlo (presets whose set-up failed are missing; the log says why).

    One sweep (:func:`tdcflc.sweep.run_sweep`) of the shipped spec into ``RUN/sweep/``, the
    whole-body walks first (the longest runs: the workers stay busy to the end); the runs the
    figures show are simulated first, here, with their logs (:func:`_logged_runs`)."""
    prepared: dict[str, ex.Prepared] = {}
    for name in opts.experiments:
        if ex.get_preset(name, opts.robot).features.led is not None:
            continue  # a led scenario: _led_experiments
        p = _stage(
            log, f"{name}: set-up", lambda name=name: ex.prepare(name, opts.quick, opts.robot)
        )
        if p is not None:
            prepared[name] = p
    if not prepared:
        return {}
    presets = sorted(prepared, key=lambda n: -_cost(prepared[n]))
    spec = reproduce_spec(opts, presets)
    store_dir = run.file(STORE)
    t0 = time.perf_counter()

    def sweep():
        from tdcflc.sweep.engine import run_sweep  # the store and Dask: imported when run
        from tdcflc.sweep.store import ResultStore

        logged = _logged_runs(spec, store_dir, log)
        run_sweep(
            spec,
            store_dir,
            executor=_executor(opts),
            workers=opts.jobs,
            progress=opts.progress,
        )
        keys = {r.key for r in spec.expand()}
        rows = [r for r in ResultStore(store_dir).table().to_pylist() if r["key"] in keys]
        return logged, rows

    got = _stage(log, "Monte Carlo", sweep)
    if got is None:
        return {}
    logged, rows = got
    counts = {n: sum(r["preset"] == n for r in rows) for n in prepared}
    log(
        f"Monte Carlo: {len(rows)} runs in {time.perf_counter() - t0:.1f} s ("
        + ", ".join(f"{n} {k}" for n, k in counts.items())
        + ")"
    )
    errors = error_rows(rows)
    if errors:
        first = errors[0]
        log.failure(
            "Monte Carlo",
            RuntimeError(
                f"{len(errors)} runs raised, left out of the summaries; first: "
                f"{first['setting']}/{first['controller']} seed {first['seed']}: "
                f"{first.get('error.type')}: {first.get('error.message')}"
            ),
        )
    summaries = summarize_rows(rows)
    out: dict[str, _Experiment] = {}
    for name, p in prepared.items():
        summary = summaries.get(name, {})
        line = cop_line(
            name, [(f"{s}/{c}", e) for s, ctrls in summary.items() for c, e in ctrls.items()]
        )
        if line:
            log(line)
        out[name] = _Experiment(p, list(spec.seeds), summary, logged.get(name, {}))
    return out


def _led_experiments(opts: ReproduceOptions, log: _Log, run: RunDir, figures: dict) -> dict:
    """The led scenarios among the experiments (``features.led``): their runs through the
    tango (:func:`tdcflc.app.led_study.run_led`), their JSON and their figure."""
    out = {}
    for name in opts.experiments:
        preset = ex.get_preset(name, opts.robot)
        if preset.features.led is None:
            continue

        def led(name=name, preset=preset):
            from tdcflc.app.led_study import run_led
            from tdcflc.report.style import figure_writer
            from tdcflc.tango.figure import tango_figure

            t0 = time.perf_counter()
            exp, figure_run = run_led(preset, quick=opts.quick, jobs=opts.jobs)
            n = sum(c["n_runs"] for c in exp["settings"]["led"]["controllers"].values())
            log(f"{name}: {n} led runs in {time.perf_counter() - t0:.1f} s")
            key = name.replace("-", "_")
            run.write_with(f"{key}.png", figure_writer(tango_figure(figure_run)))
            figures[key] = f"{key}.png"
            return exp

        exp = _stage(log, f"{name}: led runs", led)
        if exp is not None:
            out[name] = exp
    return out


def _cost(p: ex.Prepared) -> float:
    """A run's relative cost: its simulated ticks times its controlled joints' weight (the
    whole-body walk is ~5x a paper-ankle step)."""
    ticks = (p.options.duration_s or p.reference.duration_s) / p.options.control_dt_s
    return ticks * (1.0 + len(p.preset.test_joints) / 24.0)


def _figures(run: RunDir, done: dict[str, _Experiment], opts, figures: dict, log: _Log) -> None:
    """Each preset's declared figure set (``features.figures``) from its logged runs."""
    for name, e in done.items():
        kind = e.prepared.preset.features.figures
        if kind == "ankle":
            _stage(
                log,
                f"{name} figures",
                lambda e=e: figs.ankle_figures(run, e.prepared, e.logged, figures, log.failure),
            )
        elif kind == "walk":
            _walk_figures(run, name, e, opts, figures, log)


def _walk_figures(run: RunDir, name: str, e: _Experiment, opts, figures: dict, log: _Log) -> None:
    setting, controller = e.prepared.preset.features.figure_runs[0]

    def walk():
        r = e.logged[(setting, controller)]
        if not r.complete:
            log(
                f"{name} figure run ({controller}, seed {figs.FIGURE_SEED}): {r.failure.kind} at "
                f"{r.failure.time_s:.3f} s ({r.failure.joint}: {r.failure.reason})"
            )
        figs.walk_figures(
            run, e.prepared, r, e.summary, figures, lambda w, f: _stage(log, w, f), log
        )
        if not opts.render:
            log("rendering: skipped (--no-render)")
            return
        figs.walk_media(run, e.prepared, r, figures, log)

    _stage(log, f"{name} figures", walk)


def _heldout_frontier(run: RunDir, opts: ReproduceOptions, figures: dict, log: _Log, preset: str):
    """The preset's corrections at matched chattering on the evaluation seeds, from its
    shipped design file (``tdcflc tune``; its tiny-budget ``quick`` section with ``--quick``),
    and ``pareto_frontier.png``."""
    from tdcflc.report.frontier_figures import pareto_frontier_figure
    from tdcflc.report.style import figure_writer
    from tdcflc.study.design_file import load_design_file
    from tdcflc.study.heldout import evaluate_heldout, frontier_curves
    from tdcflc.sweep.pool import EnginePool

    design = load_design_file(preset=ex.get_preset(preset, opts.robot).design_file)
    t0 = time.perf_counter()
    # on the engine, into the run's store with the Monte Carlo's rows (plain TDC's runs on
    # these seeds are the Monte Carlo's: the same keys, not run again)
    with EnginePool(
        run.file(STORE),
        executor=_executor(opts),
        workers=opts.jobs,
        name="heldout",
        robot=opts.robot,
    ) as pool:
        res = evaluate_heldout(
            design,
            seeds=range(max(2, opts.n_seeds)),
            section="quick" if opts.quick else "full",
            pool=pool,
            progress=opts.progress,
        )
    log(f"{preset} held-out frontier: {res['runs']} runs in {time.perf_counter() - t0:.1f} s")
    fig = pareto_frontier_figure(**frontier_curves(res))
    run.write_with("pareto_frontier.png", figure_writer(fig))
    figures["pareto_frontier"] = "pareto_frontier.png"
    return res


def _deviations_text() -> str | None:
    """docs/deviations.md, shipped in the package as ``tdcflc/data/deviations.md`` (a link to it
    in the source tree), so that an installed package writes every deviation into report.md."""
    path = files("tdcflc") / "data" / "deviations.md"
    return path.read_text(encoding="utf-8") if path.is_file() else None


def reproduce(opts: ReproduceOptions) -> Path:
    """Run everything and return the completed run folder.

    A stage that raises is recorded in results.json ``failed_stages`` (and ``messages``) and the
    job goes on; ``tdcflc reproduce`` then exits with 4, so a broken stage never passes for done.
    """
    from tdcflc.sweep.store import ResultStore  # pyarrow: not for --help

    t_start = time.perf_counter()
    keep = (STORE,) if opts.resume else ()
    if opts.out is None:
        if opts.resume:
            raise ParameterError("resume needs the run folder (out): the one to continue")
        run = RunDir.create(root="runs", overwrite=opts.overwrite, command="reproduce")
    else:
        out = Path(opts.out)
        stored = out.with_name(out.name + PARTIAL_SUFFIX) / STORE
        if opts.resume and stored.exists():
            ResultStore(stored)  # a store that cannot be read is named before anything changes
        run = RunDir.create(
            root=out.parent, name=out.name, overwrite=opts.overwrite, keep=keep, command="reproduce"
        )
    log = _Log(opts.progress)
    if opts.resume:
        held = len(ResultStore(run.file(STORE))) if run.kept else 0
        log(f"resumed {run.path}: {held} runs stored in {STORE}/ are not run again")
    figures: dict[str, str] = {}
    with run:
        _stage(log, "fig2/fig3", lambda: figs.fis_figures(run, figures))
        done = _monte_carlo(opts, log, run)
        experiments = {n: experiment_json(e.prepared, e.summary, e.seeds) for n, e in done.items()}
        experiments.update(_led_experiments(opts, log, run, figures))
        heldout = None
        compared = [p for p in opts.experiments if ex.get_preset(p, opts.robot).features.frontier]
        if compared:  # results.json holds one frontier: the first preset that declares it
            heldout = _stage(
                log,
                f"{compared[0]}: held-out frontier",
                lambda: _heldout_frontier(run, opts, figures, log, compared[0]),
            )
        _figures(run, done, opts, figures, log)
        for name in STUDY_PRESET_NAMES:
            if name not in experiments and name in opts.experiments:
                log(f"{name}: no results (see the messages above)")
        results = results_dict(
            command=opts.command,
            quick=opts.quick,
            wall_time_s=math.nan,
            messages=log.messages,
            failed_stages=log.failed,
            figures=figures,
            experiments=experiments,
            frontier=heldout,
            robot=opts.robot,
        )
        results["wall_time_s"] = time.perf_counter() - t_start
        run.write_json("results.json", results)

        def report():
            write_report(results, figures, run.file("report.md"), _deviations_text())
            return True

        if _stage(log, "report.md", report) is None and not run.file("report.md").exists():
            run.write_text(
                "report.md",
                "# tdcflc reproduce\n\nreport.md could not be written:\n\n"
                + "\n".join(f"- {m}" for m in log.messages)
                + "\n",
            )
            run.write_json("results.json", results)
        # report.html: report.md as one self-contained page (a failure is recorded, like above)
        if _stage(log, "report.html", lambda: write_html_report(run.file("report.md"))) is None:
            run.write_json("results.json", results)
        missing = [f for f in figures.values() if not run.file(f).is_file()]
        if missing:  # a file listed in results.json is not there: never rename this into place
            raise RunFolderError(
                f"run folder {str(run.path)!r} lacks {', '.join(missing)}, which results.json "
                "lists (was the folder removed or changed by another process?)"
            )
    return run.final_path
