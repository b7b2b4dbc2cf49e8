"""Command ``tdcflc benchmark``: the comparison that survives (issue 26) on the sweep engine,
every family tuned in independent repeats and scored on 100 held-out seeds, with intervals over
seeds and tuning repeats (:mod:`tdcflc.study.benchmark`, docs/study.md "The benchmark")."""

from __future__ import annotations

# The defaults of tdcflc.study.benchmark.BenchmarkBudget and REPEAT_BUDGET, here so that
# building the parser imports neither the study nor MuJoCo (a test keeps them equal).
SEEDS, REPEATS, PARTICLES, ITERATIONS, N_DENSE, N_BOOT = 100, 5, 8, 5, 16, 2000
TV_LEVELS = (1.1, 1.5, 2.5)
FIRST_SEED = 2000


def register(subparsers) -> None:
    from tdcflc.app.options import add_overwrite_option, add_robot_options

    b = subparsers.add_parser(
        "benchmark",
        help="every family (the equal-capacity PWL and the literature's variants too) tuned in "
        "repeats, compared on 100 held-out seeds with intervals over seeds and repeats",
        description="Tunes every correction family --repeats times (PSO seeds 0..R-1, training "
        "seeds only), picks each repeat's dense training-frontier designs over 1.02x-3x TDC's "
        "TV, runs them on held-out seeds 2000.. and writes the comparison at matched TV, TV at "
        "matched RMS and the integrated gap, each interval naming its uncertainty sources. The "
        "runs go through the sweep engine's store: the same command resumes a killed run.",
    )
    b.add_argument("preset", nargs="?", default="paper-ankle")
    b.add_argument("--setting", help="the preset's setting (mbar-model; with --carry-over "
                   "mbar-model-limit6)")  # fmt: skip
    b.add_argument("--seeds", type=int, default=SEEDS,
                   help=f"held-out seeds, from {FIRST_SEED} ({SEEDS})")  # fmt: skip
    b.add_argument("--repeats", type=int, default=REPEATS, help=f"tuning repeats ({REPEATS})")
    b.add_argument("--particles", type=int, default=PARTICLES, help=f"PSO particles ({PARTICLES})")
    b.add_argument("--iterations", type=int, default=ITERATIONS,
                   help=f"PSO iterations per TV level ({ITERATIONS})")  # fmt: skip
    b.add_argument("--tv-levels", type=float, nargs="+", default=list(TV_LEVELS),
                   help="TV budgets of each repeat's PSO runs, x TDC's")  # fmt: skip
    b.add_argument("--n-dense", type=int, default=N_DENSE,
                   help=f"TV targets of each repeat's dense selection ({N_DENSE})")  # fmt: skip
    b.add_argument("--n-boot", type=int, default=N_BOOT, help=f"bootstrap draws ({N_BOOT})")
    b.add_argument("--families", nargs="+", metavar="NAME",
                   help="only these correction families (default: every one)")  # fmt: skip
    b.add_argument("--carry-over", metavar="FILE",
                   help="no tuning: run the designs of this earlier benchmark's results "
                   "under --setting (default then: the 6 N m ankle limit, mbar-model-limit6) "
                   "on --seeds held-out seeds; preset and tuning options: the file's")  # fmt: skip
    b.add_argument("--out", metavar="FILE", default="benchmark.json")
    add_overwrite_option(b, "replace an existing --out file")
    add_robot_options(b)
    b.add_argument("--store", metavar="DIR", help="the sweep store (default: --out's .store)")
    b.add_argument("--jobs", type=int, default=2, help="worker processes (2)")
    b.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler instead of local processes")  # fmt: skip
    b.add_argument("--no-progress", action="store_true")
    b.set_defaults(func=_benchmark)
    register_report(subparsers)


def budget_of(args):
    """The :class:`~tdcflc.study.benchmark.BenchmarkBudget` of parsed arguments (checked
    before any run)."""
    import dataclasses

    from tdcflc.errors import check_count
    from tdcflc.study.benchmark import REPEAT_BUDGET, BenchmarkBudget

    check_count("--seeds", args.seeds, minimum=2, maximum=10_000)
    check_count("--repeats", args.repeats, minimum=1, maximum=100)
    check_count("--particles", args.particles, minimum=1, maximum=10_000)
    check_count("--iterations", args.iterations, minimum=1, maximum=10_000)
    check_count("--n-dense", args.n_dense, minimum=2, maximum=200)
    check_count("--n-boot", args.n_boot, minimum=100, maximum=1_000_000)
    check_count("--tv-levels (how many values)", len(args.tv_levels), minimum=1, maximum=100)
    tune = dataclasses.replace(
        REPEAT_BUDGET,
        particles=args.particles,
        iterations=args.iterations,
        tv_levels=tuple(args.tv_levels),
        starts=min(REPEAT_BUDGET.starts, args.particles),
    )
    return BenchmarkBudget(
        repeats=args.repeats,
        tune=tune,
        seeds=tuple(range(FIRST_SEED, FIRST_SEED + args.seeds)),
        n_dense=args.n_dense,
        n_boot=args.n_boot,
    )


def _benchmark(args) -> int:
    import json
    import sys
    from pathlib import Path

    from tdcflc.app.options import robot_ref
    from tdcflc.errors import ParameterError
    from tdcflc.files import check_output_path
    from tdcflc.files.atomic import atomic_write_text
    from tdcflc.processes import check_workers, terminate_on_sigterm
    from tdcflc.study import experiments as ex
    from tdcflc.study.benchmark import carry_over, check_families, per_run_s, run_benchmark
    from tdcflc.study.declaration import BENCHMARK_LIMIT_SETTING
    from tdcflc.sweep.pool import EnginePool

    budget = budget_of(args)  # every count checked before any work
    jobs, note = check_workers("--jobs", args.jobs)
    check_families(args.families)
    source = None
    if args.carry_over:
        src = Path(args.carry_over)
        try:
            source = json.loads(src.read_text())
        except (OSError, ValueError) as e:
            raise ParameterError(f"--carry-over {src}: not a readable JSON file ({e})") from None
        if not isinstance(source, dict) or "preset" not in source:
            raise ParameterError(f"--carry-over {src}: not a tdcflc benchmark result")
        args.preset = source["preset"]
        args.setting = args.setting or BENCHMARK_LIMIT_SETTING
    args.setting = args.setting or "mbar-model"
    if source is not None and "robot" in source and args.robot == "darwin":
        # a carry-over runs on its source's robot unless --robot names another
        args.robot = source["robot"]["robot"]
        args.scale_disturbance = source["robot"]["disturbance_scaling"] == "weight-leg"
    robot = robot_ref(args)
    given = {"robot": str(robot.robot), "disturbance_scaling": robot.disturbance_scaling}
    if source is not None and source.get("robot", given) != given:
        raise ParameterError(
            f"--carry-over {args.carry_over}: its designs were run on {source['robot']}, "
            f"--robot gives {given}; valid: the source's robot"
        )
    ex.get_preset(args.preset, robot).setting(args.setting)
    out = Path(args.out)
    check_output_path(out, overwrite=args.overwrite, suffixes=(".json",), what="--out")
    if note:
        print(f"tdcflc benchmark: {note}", file=sys.stderr)
    store = Path(args.store) if args.store else out.with_suffix(".store")
    executor = "dask" if args.scheduler else ("serial" if jobs == 1 else "processes")
    print(f"tdcflc benchmark: runs on {executor}, store {store}", file=sys.stderr)
    with (
        terminate_on_sigterm(),
        EnginePool(
            store,
            executor=executor,
            workers=jobs,
            scheduler=args.scheduler,
            robot=robot,
            announce=not args.no_progress,
        ) as pool,  # fmt: skip
    ):
        if source is None:
            res = run_benchmark(
                pool,
                args.preset,
                args.setting,
                budget=budget,
                families=args.families,
                progress=not args.no_progress,
            )
        else:
            res = carry_over(
                pool, source, args.setting, seeds=budget.seeds, progress=not args.no_progress
            )
        workers = int(pool.jobs)
    res["command"] = "tdcflc benchmark " + " ".join(sys.argv[2:])
    res["workers"] = workers
    res["robot"] = given
    res["per_run_s_x_workers"] = per_run_s(res, workers)
    atomic_write_text(out, json.dumps(res, indent=1, allow_nan=False, default=_nan_none))
    print(summary_table(res))
    print(f"wrote {out}")
    return 0


def _nan_none(o):  # pragma: no cover - json calls it only for unknown types
    raise TypeError(f"not JSON: {type(o).__name__}")


def summary_table(res) -> str:
    """The benchmark's tables as Markdown: FLC over each family at matched TV, the gap."""

    def ci(e, key):
        v = e[key]
        if v is None:
            return "undefined"
        lo_hi = e["ci"]
        return f"{v:.3f} [{lo_hi[0]:.3f}, {lo_hi[1]:.3f}]" if lo_hi else f"{v:.3f}"

    cmp = res["comparison"]
    ratios = sorted({e["tv_ratio"] for e in cmp["matched_tv"]})
    lines = [
        f"held-out seeds: {res['budget']['seeds'][0]}..{res['budget']['seeds'][-1]} "
        f"({len(res['budget']['seeds'])}), repeats: {res['budget']['repeats']}, "
        f"runs {res['runs']}, wall {sum(res['wall_time_s'].values()):.0f} s",
        "",
        "| a / b | " + " | ".join(f"RMS at {r:g}x TV" for r in ratios) + " | integrated gap |",
        "|---" * (len(ratios) + 2) + "|",
    ]
    for a, b in res["comparisons"]:
        cells = [ci(e, "rms_ratio") for e in cmp["matched_tv"] if (e["a"], e["b"]) == (a, b)]
        gap = next(e for e in cmp["integrated_gap"] if (e["a"], e["b"]) == (a, b))
        lines.append(f"| {a} / {b} | " + " | ".join(cells) + f" | {ci(gap, 'gap_ratio')} |")
    lines += ["", "| family / TDC | " + " | ".join(f"{r:g}x" for r in ratios) + " |",
              "|---" * (len(ratios) + 1) + "|"]  # fmt: skip
    for c in res["families"]:
        cells = [ci(e, "rms_ratio") for e in cmp["vs_tdc"] if e["family"] == c]
        if cells:
            lines.append(f"| {c} | " + " | ".join(cells) + " |")
    lines.append("(intervals: 95 %, held-out seeds and tuning repeats)")
    return "\n".join(lines)


def register_report(subparsers) -> None:
    r = subparsers.add_parser(
        "benchmark-report",
        help="the benchmark's summary, report and frontier figure from its results "
        "(the main setting first, then its carry-overs)",
        description="Reads tdcflc benchmark results (the tuned one first, then carry-overs of "
        "its designs to other settings, e.g. the 6 N m ankle limit), the plant's health of "
        "their held-out runs from each result's store, and writes a new folder with "
        "summary.json (what the package ships as tdcflc/data/benchmark/paper-ankle.json), "
        "benchmark.md and benchmark_frontier.png.",
    )
    r.add_argument("results", nargs="+", metavar="RESULT.json")
    r.add_argument("--store", metavar="DIR", action="append",
                   help="the store of each result, in order (default: RESULT.store)")  # fmt: skip
    r.add_argument("--out", metavar="DIR", required=True, help="the new folder")
    from tdcflc.app.options import add_overwrite_option

    add_overwrite_option(r, "replace an existing --out folder")
    r.set_defaults(func=_benchmark_report)


def store_health(store, setting: str, seeds) -> dict:
    """The plant's health of ``setting``'s runs on ``seeds`` in a sweep store, per controller
    (:func:`tdcflc.sweep.summary.summarize_rows`' ``health``)."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.dataset as ds

    from tdcflc.sweep.store import ResultStore
    from tdcflc.sweep.summary import summarize_rows

    flt = (ds.field("setting") == setting) & pc.is_in(
        ds.field("seed"), value_set=pa.array([int(s) for s in seeds], pa.int64())
    )
    rows = ResultStore(store).table(filter=flt).to_pylist()
    out = {}
    for preset in summarize_rows(rows).values():
        for c, e in preset.get(setting, {}).items():
            if e.get("health") is not None:
                out[c] = e["health"]
    return out


def _benchmark_report(args) -> int:
    import json
    import sys
    from pathlib import Path

    from tdcflc.errors import ParameterError
    from tdcflc.files import RunDir
    from tdcflc.report.benchmark import markdown
    from tdcflc.report.benchmark_figures import benchmark_frontier_figure
    from tdcflc.report.benchmark_summary import summarize
    from tdcflc.report.style import figure_writer

    paths = [Path(p) for p in args.results]
    stores = (
        [Path(s) for s in args.store] if args.store else [p.with_suffix(".store") for p in paths]
    )
    if len(stores) != len(paths):
        raise ParameterError(
            f"--store given {len(stores)} times for {len(paths)} results; valid: once per "
            "result, in order, or not at all"
        )
    results = []
    for p, s in zip(paths, stores, strict=True):
        try:
            results.append(json.loads(p.read_text()))
        except (OSError, ValueError) as e:
            raise ParameterError(f"result {p}: not a readable JSON file ({e})") from None
        if not (s / "store.json").is_file():
            raise ParameterError(f"--store {s}: not a sweep store (no store.json) for {p}")
    out = Path(args.out)
    run = RunDir.create(root=out.parent, name=out.name, overwrite=args.overwrite,
                        command="benchmark-report")  # fmt: skip
    with run:
        health = [
            store_health(s, r["setting"], r["budget"]["seeds"])
            for r, s in zip(results, stores, strict=True)
        ]
        command = "tdcflc benchmark-report " + " ".join(sys.argv[2:])
        summary = summarize(results, health, command=command)
        run.write_json("summary.json", summary)
        run.write_text("benchmark.md", markdown(summary))
        run.write_with("benchmark_frontier.png", figure_writer(benchmark_frontier_figure(summary)))
    print(markdown(summary).split("## Setting")[0].strip())
    print(f"wrote {out}")
    return 0
