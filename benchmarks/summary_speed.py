"""The summary log and the benchmark controllers on the compiled tick: what a scoring run costs.

Three measurements (issue 25's leftovers), each a median over repetitions, ratios taken in one
process (or between child processes alternating on the same machine):

- **per-run CPU of each benchmark controller** (``time.process_time``, which the machine's
  other load hardly inflates): ``scoring.run_job`` of a paper-ankle run (``mbar-model``, the
  design at each family's second starting point, as ``benchmark_budget.py --cpu``), on this
  tree and on ``--baseline SRC`` (the parent commit's ``src``), in alternating child processes;
- **summary against full log** (this tree): CPU of ``run_case(log="full")`` + the plant health
  + the CoP check from the logs, against ``run_case(log="summary")`` (the same figures counted
  as the run goes), TDC-FLC on paper-ankle and whole-body, interleaved;
- **Monte Carlo runs per second per core against bare loops** (``tick_speed.mc_ratios``: the
  bare ``mj_step`` loops of the same runs over ``montecarlo.run_task``, wall time in one
  process), on both trees.

    python benchmarks/summary_speed.py [--repeats 5] [--baseline /work/wt-summary-base/src]
        [--rounds 1] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

BENCH = ("tdc-pwl", "tdc-asmc", "tdc-pntsm", "tdc-flc")


def run_cpu(repeats: int) -> dict:
    """CPU s per ``run_job`` of each controller of BENCH (median of ``repeats`` seeds)."""
    from tdcflc.control import FamilySpaces
    from tdcflc.study.families import families
    from tdcflc.study.scoring import RunJob, run_job

    fams = families(FamilySpaces(), benchmark=True)
    jobs = {c: json.dumps(fams[c].from_vector(fams[c].starts(3)[1]), sort_keys=True)
            for c in BENCH}  # fmt: skip
    for c, text in jobs.items():
        run_job(RunJob("paper-ankle", "mbar-model", c, text, 1000))  # compile, prepare
    out: dict = {c: [] for c in BENCH}
    for s in range(repeats):
        for c, text in jobs.items():  # interleaved
            t0 = time.process_time()
            run_job(RunJob("paper-ankle", "mbar-model", c, text, 1001 + s))
            out[c].append(time.process_time() - t0)
    return {c: statistics.median(v) for c, v in out.items()}


def summary_vs_full(repeats: int) -> dict:
    """CPU s of a run and its figures, with the whole logs and with the summary log."""
    from tdcflc.sim.balance import cop_support_margin
    from tdcflc.study import experiments as ex

    out = {}
    for preset in ("paper-ankle", "whole-body"):
        prep = ex.prepare(preset, False)
        model = prep.model_by_limit[prep.preset.setting("mbar-model").torque_limit_nm]

        def one(log, seed, prep=prep, model=model):
            t0 = time.process_time()
            r = ex.run_case(prep, "mbar-model", "tdc-flc", seed, log=log)
            r.metrics(prep.preset.test_joints)
            cop_support_margin(model, r)
            return time.process_time() - t0, r

        one("full", 0)
        one("summary", 0)
        full, summ = [], []
        for s in range(repeats):
            full.append(one("full", s)[0])
            summ.append(one("summary", s)[0])
        out[preset] = {
            "full_s": statistics.median(full),
            "summary_s": statistics.median(summ),
            "ratio": statistics.median(b / a for a, b in zip(full, summ, strict=True)),
        }
    return out


def measure(repeats: int, what: str) -> dict:
    from tick_speed import mc_ratios

    res = {"cpu": run_cpu(repeats)}
    if what == "cpu-only":
        return res
    res["mc"] = mc_ratios(max(3, repeats // 2))
    if what == "all":
        res["log"] = summary_vs_full(repeats)
    return res


def text_of(this: dict, base: dict | None, args) -> str:
    lines = [
        "| controller | parent CPU s per run | this tree | this / parent |",
        "|---|---|---|---|",
    ]
    for c in BENCH:
        b = base["cpu"][c] if base else float("nan")
        t = this["cpu"][c]
        lines.append(f"| {c} | {b:.3f} | {t:.3f} | {t / b:.2f} |")
    if "mc" not in this:
        return _head(args) + "\n\n" + "\n".join(lines)
    lines += ["", "| Monte Carlo runs/s per core / bare loops | parent | this tree | target |",
              "|---|---|---|---|"]  # fmt: skip
    for p in ("paper-ankle", "whole-body"):
        b = base["mc"][p]["ratio"] if base else float("nan")
        lines.append(f"| {p} | {b:.2f} | {this['mc'][p]['ratio']:.2f} | >= 0.80 |")
    if "log" in this:
        lines += ["", "| TDC-FLC run + figures, CPU s | full log | summary log | summary / full |",
                  "|---|---|---|---|"]  # fmt: skip
        for p, m in this["log"].items():
            lines.append(f"| {p} | {m['full_s']:.3f} | {m['summary_s']:.3f} | {m['ratio']:.3f} |")
    return _head(args) + "\n\n" + "\n".join(lines)


def _head(args) -> str:
    load = os.getloadavg()[0]
    return (
        f"`python benchmarks/summary_speed.py {' '.join(sys.argv[1:])}` on {os.uname().nodename} "
        f"({os.cpu_count()} cores, load average {load:.1f} at the end, shared with other "
        f"engineers' jobs), {time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC. CPU rows: "
        f"`process_time`, medians of {args.repeats} seeds, interleaved; Monte Carlo rows: wall "
        "time of the bare loops over `run_task`'s in one process (tick_speed.mc_ratios), "
        f"medians; the parent and this tree in {args.rounds} round(s) of alternating child "
        "processes."
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline", metavar="SRC", help="also measure this source tree (children)")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--no-write", action="store_true")
    ap.add_argument("--cpu-only", action="store_true", help="only the per-run CPU rows")
    ap.add_argument("--child", choices=("all", "cpu", "cpu-only"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    np.seterr(all="ignore")
    if args.child:
        print(json.dumps(measure(args.repeats, args.child)))
        return 0
    here = str(Path(__file__).resolve().parent.parent / "src")
    what = "cpu-only" if args.cpu_only else "all"
    trees = [("this", here, what)]
    if args.baseline:
        trees.append(("parent", args.baseline, "cpu-only" if args.cpu_only else "cpu"))
    runs: dict[str, list[dict]] = {label: [] for label, _, _ in trees}
    for _ in range(args.rounds):
        for label, src, what in trees:
            env = {**os.environ, "PYTHONPATH": src}
            cmd = [sys.executable, __file__, "--child", what, "--repeats", str(args.repeats)]
            out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env)
            runs[label].append(json.loads(out.stdout.strip().splitlines()[-1]))
    from tick_speed import _median_of

    this = _median_of(runs["this"])
    base = _median_of(runs["parent"]) if args.baseline else None
    text = text_of(this, base, args)
    print(text)
    if not args.no_write:
        from _results import write_section

        write_section("summary_speed", "The summary log and the compiled benchmark controllers",
                      text)  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
