"""``tdcflc reproduce``: the paper's experiment and the whole-body walk, end to end.

Stages (each one that needs a part not built yet is reported as "not built yet" and skipped, so
the command always runs):

1. Fig. 2 / 3 (membership functions, control surface) from the fuzzy part's plots;
2. Monte Carlo of ``paper-ankle`` and ``whole-body`` over ``seeds`` noise seeds, every controller
   on the same seeds, across ``jobs`` processes;
3. one logged run per figure: Fig. 6-9, the paper's M-bar = 1, ZMP against CoP, the double-support
   leg torques, per-joint errors, the PSO convergence, Fig. 10 filmstrip and the walk video;
4. ``results.json`` (schema ``tdcflc.results/1``, docs/results-format.md) and ``report.md``.

Everything goes into a new run folder (``runs/<UTC timestamp>/`` by default), written as
``<name>.partial`` and renamed when complete; an existing folder is never replaced unless
``overwrite``.
"""

from __future__ import annotations

import datetime as _dt
import math
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tdcflc import __version__
from tdcflc.errors import ParameterError, RenderingUnavailableError
from tdcflc.sim import experiments as ex
from tdcflc.sim.montecarlo import Task, run_tasks, summarize

SCHEMA = "tdcflc.results/1"
PAPER = {"tdc_rms": 1.4036, "tdc_flc_rms": 0.4531, "ratio": round(0.4531 / 1.4036, 4)}
FIGURE_SETTING = "mbar-model"
LEFT_LEG = (
    "l_hip_yaw",
    "l_hip_roll",
    "l_hip_pitch",
    "l_knee_pitch",
    "l_ankle_pitch",
    "l_ankle_roll",
)
RIGHT_LEG = tuple("r" + j[1:] for j in LEFT_LEG)


@dataclass(frozen=True, kw_only=True)
class ReproduceOptions:
    """What ``tdcflc reproduce`` runs."""

    quick: bool = False
    seeds: int | None = None
    """Noise seeds per (setting, controller); default 20, 3 with ``quick``."""
    jobs: int = 2
    out: str | None = None
    """Run folder; default ``runs/<UTC timestamp>``."""
    overwrite: bool = False
    progress: bool = True
    render: bool = True
    experiments: tuple[str, ...] = ex.PRESET_NAMES
    command: str = "tdcflc reproduce"

    def __post_init__(self) -> None:
        if self.seeds is not None and int(self.seeds) < 1:
            raise ParameterError(f"seeds must be >= 1, got {self.seeds!r}")
        if int(self.jobs) < 1:
            raise ParameterError(f"jobs must be >= 1, got {self.jobs!r}")
        for e in self.experiments:
            ex.get_preset(e)

    @property
    def n_seeds(self) -> int:
        return int(self.seeds) if self.seeds is not None else (3 if self.quick else 20)


class _Log:
    def __init__(self, progress: bool) -> None:
        self.messages: list[str] = []
        self.failed: list[str] = []
        """Stages that raised (a bug or a broken environment, not a part not built yet)."""
        self.progress = progress

    def __call__(self, msg: str) -> None:
        self.messages.append(msg)
        if self.progress:
            print(f"[reproduce] {msg}", file=sys.stderr, flush=True)


def _stage(log: _Log, what: str, fn: Callable[[], object]):
    """Run a stage; a missing part or a failure becomes a message, never a crash."""
    try:
        return fn()
    except ex.PartNotBuiltError as exc:
        log(f"{what}: skipped, {exc}")
    except RenderingUnavailableError as exc:
        log(f"{what}: rendering unavailable: {exc}")
    except Exception as exc:  # report, keep going: the command always completes
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        log.failed.append(what)
        log(f"{what}: failed: {tb}")
    return None


# --------------------------------------------------------------------------- stages
def _fis_figures(run, figures: dict, log: _Log) -> None:
    membership_figure = ex.need("tdcflc.report.fis_plots", "membership_figure")
    surface_figure = ex.need("tdcflc.report.fis_plots", "surface_figure")
    paper_fis = ex.need("tdcflc.fuzzy", "paper_fis")
    for key, fig in (
        ("fig2_membership", membership_figure(paper_fis("paper"))),
        ("fig3_surface", surface_figure(paper_fis("paper"))),
        ("fig3_surface_sign_consistent", surface_figure(paper_fis("sign-consistent"))),
    ):
        run.savefig(fig, f"{key}.png")
        figures[key] = f"{key}.png"


def _monte_carlo(opts: ReproduceOptions, log: _Log) -> tuple[dict, dict]:
    """Run every preset's Monte Carlo; returns (summaries, prepared info per preset)."""
    seeds = list(range(opts.n_seeds))
    summaries: dict = {}
    info: dict = {}
    for name in opts.experiments:
        preset = ex.get_preset(name)

        def prep(name=name):
            return ex.prepare(name, opts.quick)

        p = _stage(log, f"{name}: set-up", prep)
        if p is None:
            continue
        tasks = [
            Task(name, s.name, c, seed, opts.quick)
            for s in preset.settings
            for c in ex.CONTROLLERS
            for seed in seeds
        ]
        t0 = time.perf_counter()
        runs = _stage(
            log,
            f"{name}: Monte Carlo",
            lambda tasks=tasks: run_tasks(tasks, jobs=opts.jobs, progress=opts.progress),
        )
        if runs is None:
            continue
        log(f"{name}: {len(tasks)} runs in {time.perf_counter() - t0:.1f} s")
        summaries[name] = summarize(runs).get(name, {})
        for setting, ctrls in summaries[name].items():
            for c, e in ctrls.items():
                if e.get("cop"):
                    log(
                        f"{name} / {setting} / {c}: CoP inside the support polygon of the loaded "
                        f"feet on {100 * e['cop']['fraction_inside_min']:.1f} % of the checked "
                        f"samples of the worst run (1 mm tolerance); worst signed distance "
                        f"{1000 * e['cop']['min_margin_m']:.3f} mm (> 0 inside)"
                    )
        info[name] = {"prepared": p, "seeds": seeds}
    return summaries, info


def _experiment_json(name: str, summary: dict, info: dict) -> dict:
    p: ex.Prepared = info["prepared"]
    preset = p.preset
    settings = {}
    for s in preset.settings:
        mbar = p.mbar(s)
        settings[s.name] = {
            "description": s.description,
            "mbar": {j: float(m) for j, m in zip(preset.test_joints, mbar, strict=True)},
            "torque_limit_nm": s.torque_limit_nm,
            "controllers": summary.get(s.name, {}),
        }
    config = preset.to_json()
    config.update(
        {
            "quick": p.quick,
            "duration_s": float(p.options.duration_s or p.reference.duration_s),
            "mbar_model_alpha": p.mbar_alpha,
            "mbar_model_rho": p.mbar_rho,
            "simulation": p.options.to_json(),
            "trajectory_meta": _jsonable_meta(getattr(p.trajectory, "meta", {})),
        }
    )
    return {"config": config, "seeds": info["seeds"], "settings": settings}


def _jsonable_meta(meta) -> dict:
    out = {}
    for k, v in dict(meta or {}).items():
        if isinstance(v, (str, int, float, bool)) or v is None:
            out[k] = v
    return out


def _paper_comparison(experiments: dict) -> dict:
    out: dict = {"paper": dict(PAPER), "ours": None}
    try:
        ctrl = experiments["paper-ankle"]["settings"][FIGURE_SETTING]["controllers"]
    except KeyError:
        return out
    j = "l_ankle_pitch"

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
        "experiment": "paper-ankle",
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


def _ankle_figures(run, p: ex.Prepared, seed: int, figures: dict, log: _Log) -> None:
    from tdcflc.report import figures as F

    j = "l_ankle_pitch"
    runs = {}
    for c in ("tdc", "tdc-flc"):
        runs[c] = ex.run_case(p, FIGURE_SETTING, c, seed)
    r = runs["tdc-flc"]
    i = r.index(j)
    dist = p.preset.disturbances[j]

    def save(key, fig):
        run.savefig(fig, f"{key}.png")
        figures[key] = f"{key}.png"

    save(
        "fig6_disturbance",
        F.disturbance_figure(
            r.t_s,
            r.coulomb[:, i],
            r.viscous[:, i],
            r.noise[:, i],
            noise_hold_s=dist.noise_sample_time_s,
        ),
    )
    for key, c in (("fig7_response_tdc", "tdc"), ("fig8_response_tdc_flc", "tdc-flc")):
        rr = runs[c]
        save(key, F.response_figure(rr.t_s, rr.q_ref[:, i], rr.q[:, i], c.upper()))
    save(
        "fig9_torque",
        F.torque_figure(r.t_s, {c.upper(): rr.tau_applied[:, i] for c, rr in runs.items()}),
    )
    try:
        paper = ex.run_case(p, "mbar-paper", "tdc", seed)
        why = f", {paper.failure.kind} at {paper.failure.time_s:.3f} s" if paper.failure else ""
        save(
            "mbar_paper_response_tdc",
            F.response_figure(paper.t_s, paper.q_ref[:, i], paper.q[:, i], f"TDC, M-bar = 1{why}"),
        )
    except Exception as exc:  # the figure is an extra; say why it is missing
        log.failed.append("mbar_paper_response_tdc")
        log(f"mbar_paper_response_tdc: failed: {exc}")


def _walk_figures(
    run, p: ex.Prepared, seed: int, summary: dict, figures: dict, log: _Log, render: bool
) -> None:
    from tdcflc.report import figures as F

    def save(key, fig):
        run.savefig(fig, f"{key}.png")
        figures[key] = f"{key}.png"

    r = ex.run_case(p, FIGURE_SETTING, "tdc-flc", seed)
    if not r.complete:
        log(
            f"whole-body figure run (tdc-flc, seed {seed}): {r.failure.kind} at "
            f"{r.failure.time_s:.3f} s ({r.failure.joint}: {r.failure.reason})"
        )
    traj = p.trajectory
    n = r.n_done
    labels = {0: "none", 1: "left", 2: "right", 3: "double"}
    planned = np.array([labels[int(c)] for c in r.support_planned])
    zmp = np.asarray(getattr(traj, "zmp", np.full((n, 2), np.nan)))[:n]
    _stage(log, "zmp_cop", lambda: save("zmp_cop", F.zmp_cop_figure(r.t_s, zmp, r.cop_xy, planned)))
    il = [r.index(j) for j in LEFT_LEG]
    ir = [r.index(j) for j in RIGHT_LEG]
    _stage(
        log,
        "double_support_torques",
        lambda: save(
            "double_support_torques",
            F.double_support_torques_figure(
                r.t_s,
                r.tau_applied[:, il],
                r.tau_applied[:, ir],
                planned,
                [j[2:] for j in LEFT_LEG],
                torque_limit_nm=2.5,
            ),
        ),
    )

    def errors():
        ctrl = summary.get(FIGURE_SETTING, {})
        data = {
            c: {
                j: (v["rms_error_deg"]["mean"], v["rms_error_deg"]["std"])
                for j, v in e["joints"].items()
            }
            for c, e in ctrl.items()
            if e.get("joints") and c != "pd"
        }
        save("joint_errors", F.joint_errors_figure(data))

    _stage(log, "joint_errors", errors)
    opt = (getattr(traj, "meta", {}) or {}).get("optimizer") or {}
    if opt.get("history"):
        curves = {"best": np.asarray(opt["history"], dtype=float)}
        if opt.get("mean_history"):
            curves["swarm mean"] = np.asarray(opt["mean_history"], dtype=float)
        _stage(
            log, "pso_convergence", lambda: save("pso_convergence", F.convergence_figure(curves))
        )
    else:
        log("pso_convergence: skipped, the trajectory carries no PSO history")
    if not render:
        log("rendering: skipped (--no-render)")
        return
    from tdcflc.report import media

    model = p.model_by_limit[p.preset.setting(FIGURE_SETTING).torque_limit_nm]
    res = media.render_filmstrip(
        model, r.qpos, r.t_s, run.file("fig10_filmstrip.png"), camera="track"
    )
    if res.path is None:
        log(f"fig10_filmstrip: rendering unavailable: {res.message}")
    else:
        figures["fig10_filmstrip"] = Path(res.path).name
    vid = media.render_video(
        model,
        r.qpos,
        30.0,
        run.file("walk.mp4"),
        sample_period_s=r.dt_s,
        progress=False,
        width=480,
        height=360,
    )
    if vid.path is None:
        log(f"video: rendering unavailable: {vid.message}")
    else:
        figures["video"] = Path(vid.path).name
        if vid.message:
            log(f"video: {vid.message}")


def _deviations_text() -> str | None:
    """docs/deviations.md, shipped in the package as ``tdcflc/data/deviations.md`` (a link to it
    in the source tree), so that an installed package writes every deviation into report.md."""
    from importlib.resources import files

    path = files("tdcflc") / "data" / "deviations.md"
    return path.read_text(encoding="utf-8") if path.is_file() else None


# --------------------------------------------------------------------------- main job
def reproduce(opts: ReproduceOptions) -> Path:
    """Run everything and return the completed run folder.

    A stage that raises is recorded in results.json ``failed_stages`` (and ``messages``) and the
    job goes on; ``tdcflc reproduce`` then exits with 4, so a broken stage never passes for done.
    """
    from tdcflc.report.rundir import RunDir

    t_start = time.perf_counter()
    if opts.out is None:
        run = RunDir.create(root="runs", overwrite=opts.overwrite)
    else:
        out = Path(opts.out)
        run = RunDir.create(root=out.parent, name=out.name, overwrite=opts.overwrite)
    log = _Log(opts.progress)
    figures: dict[str, str] = {}
    with run:
        _stage(log, "fig2/fig3", lambda: _fis_figures(run, figures, log))
        summaries, info = _monte_carlo(opts, log)
        experiments = {n: _experiment_json(n, summaries[n], info[n]) for n in summaries}
        seed0 = 0
        if "paper-ankle" in info:
            _stage(
                log,
                "paper-ankle figures",
                lambda: _ankle_figures(run, info["paper-ankle"]["prepared"], seed0, figures, log),
            )
        if "whole-body" in info:
            _stage(
                log,
                "whole-body figures",
                lambda: _walk_figures(
                    run,
                    info["whole-body"]["prepared"],
                    seed0,
                    summaries["whole-body"],
                    figures,
                    log,
                    opts.render,
                ),
            )
        for name in ex.PRESET_NAMES:
            if name not in experiments and name in opts.experiments:
                log(f"{name}: no results (see the messages above)")
        results = {
            "schema": SCHEMA,
            "tdcflc_version": __version__,
            "created_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "command": opts.command,
            "quick": opts.quick,
            "wall_time_s": math.nan,
            "messages": log.messages,
            "failed_stages": log.failed,
            "figures": dict(figures),
            "experiments": experiments,
            "paper_comparison": _paper_comparison(experiments),
        }
        results["wall_time_s"] = time.perf_counter() - t_start
        run.write_json("results.json", results)

        def report():
            from tdcflc.report.markdown import write_report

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
    return run.final_path
