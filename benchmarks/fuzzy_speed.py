"""Speed and accuracy of the Mamdani engine on the paper's FIS, against scikit-fuzzy, in one run.

    python benchmarks/fuzzy_speed.py            # writes the "fuzzy_speed" section of RESULTS.md
    python benchmarks/fuzzy_speed.py --quick    # fewer repetitions, prints only

Measured: the compiled evaluator (``fis.evaluator()``) on 1, 24 (one control tick of the whole
robot) and 10,000 points; ``fis.evaluate`` (validating Python API); scikit-fuzzy's
``ControlSystemSimulation`` and its low-level functions; the numba compile time (cold, in a
fresh cache directory) and the cached load time; and the accuracy on 2,000 random points
against a 200,001-sample trapezoidal reference centroid. Times are medians of repeated calls.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parents[1] / "tests" / "fuzzy"))  # the skfuzzy bridge
from fuzzy_testlib import sk_mf, skfuzzy_control

from _results import write_section
from tdcflc.fuzzy import paper_fis


def timeit(fn, reps: int) -> tuple[float, float]:
    """(median, p99) wall time of fn() in microseconds."""
    ts = np.empty(reps)
    for k in range(reps):
        t0 = time.perf_counter()
        fn()
        ts[k] = time.perf_counter() - t0
    return float(np.median(ts) * 1e6), float(np.percentile(ts, 99) * 1e6)


def dense_reference(fis, x: np.ndarray, n: int = 200_001) -> np.ndarray:
    """Centroid by the trapezoidal rule on n output samples (independent of the engine)."""
    out = fis.outputs[0]
    y = np.linspace(*out.range, n)
    mus = [mf(y) for _, mf in out.sets]
    degs = [[mf(x[:, j]) for _, mf in v.sets] for j, v in enumerate(fis.inputs)]
    res = np.empty(len(x))
    for p in range(len(x)):
        agg = np.zeros(n)
        for r in fis.rules:
            f = min(degs[j][a - 1][p] for j, a in enumerate(r.antecedent))
            np.maximum(agg, np.minimum(f, mus[r.consequent[0] - 1]), out=agg)
        res[p] = np.trapezoid(agg * y, y) / np.trapezoid(agg, y)
    return res


def skfuzzy_ctrl(fis, n_universe: int = 201):
    """The paper FIS in skfuzzy.control; universes contain every breakpoint."""

    def uni(var):
        pts = [p for _, mf in var.sets for p in mf.params if var.range[0] <= p <= var.range[1]]
        return np.unique(np.concatenate([np.linspace(*var.range, n_universe), pts]))

    universes = (uni(fis.inputs[0]), uni(fis.inputs[1]), uni(fis.outputs[0]))
    return skfuzzy_control(fis, universes), universes


def skfuzzy_lowlevel(fis, universes):
    """One point with skfuzzy's interp_membership / fmin / fmax / defuzz."""
    import skfuzzy as fuzz

    ue, ud, uu = universes
    e_mf = [sk_mf(ue, m) for _, m in fis.inputs[0].sets]
    d_mf = [sk_mf(ud, m) for _, m in fis.inputs[1].sets]
    u_mf = [sk_mf(uu, m) for _, m in fis.outputs[0].sets]

    def point(e, d):
        de = [fuzz.interp_membership(ue, m, e) for m in e_mf]
        dd = [fuzz.interp_membership(ud, m, d) for m in d_mf]
        agg = np.zeros_like(uu)
        for r in fis.rules:
            f = np.fmin(de[r.antecedent[0] - 1], dd[r.antecedent[1] - 1])
            agg = np.fmax(agg, np.fmin(f, u_mf[r.consequent[0] - 1]))
        return fuzz.defuzz(uu, agg, "centroid")

    return point


def compile_times() -> tuple[float, float]:
    """(cold compile, cached load) of the kernel in fresh processes [s]."""
    code = (
        "import time; t=time.perf_counter(); from tdcflc.fuzzy import paper_fis; "
        "paper_fis().evaluator()(__import__('numpy').zeros((1, 2)), __import__('numpy').empty(1)); "
        "print(time.perf_counter()-t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        run = [sys.executable, "-c", code]
        cold = float(subprocess.run(run, env=env, capture_output=True, text=True).stdout)
        warm = float(subprocess.run(run, env=env, capture_output=True, text=True).stdout)
    return cold, warm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions; do not write")
    args = parser.parse_args()
    reps = 300 if args.quick else 3000
    sk_reps = 5 if args.quick else 30
    rng = np.random.default_rng(0)
    fis = paper_fis("paper")
    ev = fis.evaluator()
    rows = []
    ours = {}
    for n in (1, 24, 10_000):
        x = np.ascontiguousarray(rng.uniform(-1, 1, (n, 2)))
        out = np.empty(n)
        ev(x, out)
        med, p99 = timeit(
            lambda x=x, out=out: ev(x, out), reps if n < 1000 else max(20, reps // 100)
        )
        ours[n] = med
        rows.append(("tdcflc `evaluator()` (numba, exact centroid)", n, med, p99))
    x24 = rng.uniform(-1, 1, (24, 2))
    med, p99 = timeit(lambda: fis.evaluate(x24), reps)
    rows.append(("tdcflc `evaluate()` (validating API)", 24, med, p99))
    fm = replace(fis, sampling="matlab")
    evm = fm.evaluator()
    out24 = np.empty(24)
    x24c = np.ascontiguousarray(x24)
    evm(x24c, out24)
    med, p99 = timeit(lambda: evm(x24c, out24), reps)
    rows.append(("tdcflc `evaluator()`, MATLAB 101-sample mode", 24, med, p99))

    from skfuzzy import control as ctrl

    system, universes = skfuzzy_ctrl(fis)
    sim1 = ctrl.ControlSystemSimulation(system)

    def sk_one():
        sim1.input["err"] = float(rng.uniform(-1, 1))
        sim1.input["derr"] = float(rng.uniform(-1, 1))
        sim1.compute()

    sk = {}
    sk[1], p99 = timeit(sk_one, sk_reps)
    rows.append(("scikit-fuzzy `ControlSystemSimulation`", 1, sk[1], p99))
    sim24 = ctrl.ControlSystemSimulation(system)

    def sk_24():
        sim24.input["err"] = x24[:, 0]
        sim24.input["derr"] = x24[:, 1]
        sim24.compute()

    sk[24], p99 = timeit(sk_24, sk_reps)
    rows.append(("scikit-fuzzy `ControlSystemSimulation` (array input)", 24, sk[24], p99))
    point = skfuzzy_lowlevel(fis, universes)
    lo1, p99 = timeit(lambda: point(0.3, -0.1), sk_reps * 10)
    rows.append(("scikit-fuzzy low-level (interp_membership, fmin/fmax, defuzz)", 1, lo1, p99))
    lo24, p99 = timeit(lambda: [point(e, d) for e, d in x24], sk_reps)
    rows.append(("scikit-fuzzy low-level, loop", 24, lo24, p99))

    # accuracy on 2,000 random points against the 200,001-sample reference
    xa = rng.uniform(-1, 1, (2000, 2))
    ref = dense_reference(fis, xa)
    diff = np.abs(fis.evaluate(xa) - ref)
    err_ours = float(diff.max())
    worst = xa[np.argsort(diff)[-3:]]  # the reference refined 10x at the 3 worst points
    err_fine = float(np.abs(fis.evaluate(worst) - dense_reference(fis, worst, 2_000_001)).max())
    err_matlab = float(np.abs(fm.evaluate(xa) - ref).max())
    sim_a = ctrl.ControlSystemSimulation(system)
    sim_a.input["err"] = xa[:, 0]
    sim_a.input["derr"] = xa[:, 1]
    sim_a.compute()
    err_sk = float(np.abs(np.asarray(sim_a.output["u"]) - ref).max())
    cold, warm = compile_times()

    table = ["| implementation | points per call | median [µs] | p99 [µs] | µs per point |"]
    table.append("|---|---:|---:|---:|---:|")
    for name, n, med, p99 in rows:
        table.append(f"| {name} | {n:,} | {med:,.2f} | {p99:,.2f} | {med / n:,.3f} |")
    body = "\n".join(
        [
            "Paper FIS (`paper_fis('paper')`, 21 rules, min/max/min/max, centroid), random inputs "
            "in [-1, 1]². scikit-fuzzy 0.5 with 201-point universes plus every breakpoint. "
            "Command: `python benchmarks/fuzzy_speed.py`.",
            "",
            *table,
            "",
            "| check | target | measured |",
            "|---|---|---|",
            f"| one tick, 24 points | ≤ 20 µs (target 5 µs) | {ours[24]:.2f} µs |",
            f"| a single point | ≤ 10 µs | {ours[1]:.2f} µs |",
            f"| 10,000 points | ≤ 1 µs per point | {ours[10_000] / 1e4:.3f} µs per point |",
            f"| accuracy, 2,000 random points vs 200,001-sample centroid | ≤ 1e-9 | "
            f"{err_ours:.2e} |",
            "",
            f"Ratios in this run: scikit-fuzzy ControlSystemSimulation / tdcflc = "
            f"{sk[24] / ours[24]:,.0f}× at 24 points, {sk[1] / ours[1]:,.0f}× at 1 point; "
            f"scikit-fuzzy low-level loop / tdcflc = {lo24 / ours[24]:,.0f}× at 24 points.",
            "",
            f"Accuracy against the same reference: scikit-fuzzy ControlSystemSimulation "
            f"{err_sk:.2e}; tdcflc MATLAB 101-sample mode {err_matlab:.2e} (MATLAB's own "
            f"discretisation, reproduced on purpose). The {err_ours:.1e} of tdcflc is the "
            f"reference's own O(h²) error: at the 3 worst points a 2,000,001-sample reference "
            f"differs by {err_fine:.1e}.",
            "",
            f"numba kernel: first call in a fresh cache {cold:.1f} s (compile, then cached on "
            f"disk, `cache=True`); a new process with the cache warm: {warm:.2f} s "
            f"(import + load + first call).",
        ]
    )
    print(body)
    if not args.quick:
        print(write_section("fuzzy_speed", "Fuzzy engine speed and accuracy (tdcflc.fuzzy)", body))


if __name__ == "__main__":
    main()
