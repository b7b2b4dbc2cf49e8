"""PSO (ours) against scipy's differential evolution and random search on the same gait cost
with the same number of cost evaluations, over several seeds.

Run: ``python benchmarks/optimizer_compare.py`` (about a minute). Writes the
``optimizer_compare`` section of benchmarks/RESULTS.md.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from scipy.optimize import differential_evolution

from _results import write_section
from tdcflc.gait.cost import GaitProblem, GaitProblemSpec
from tdcflc.gait.defaults import ONE_STEP, PSO_ITERATIONS, PSO_PARTICLES
from tdcflc.gait.generate import proxy_plan
from tdcflc.gait.parameterization import PARAM_BOUNDS
from tdcflc.gait.pso import PSOSettings, pso_minimize

SEEDS = (1, 2, 3, 4, 5)


class Counted:
    """The batch cost, counting evaluations and recording the best-so-far after each one."""

    def __init__(self, problem: GaitProblem) -> None:
        self.problem, self.trace = problem, []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        f = self.problem(x)
        for v in f:
            self.trace.append(min(v, self.trace[-1]) if self.trace else v)
        return f


def main() -> None:
    problem = GaitProblem(GaitProblemSpec(plan=proxy_plan(ONE_STEP)))
    budget = PSO_PARTICLES * (PSO_ITERATIONS + 1)
    d = len(PARAM_BOUNDS)
    results: dict[str, list[tuple[float, float, list[float]]]] = {"PSO": [], "DE": [], "random": []}
    for seed in SEEDS:
        c = Counted(problem)
        t0 = time.perf_counter()
        pso_minimize(
            c,
            PARAM_BOUNDS,
            rng=np.random.default_rng(seed),
            settings=PSOSettings(particles=PSO_PARTICLES, iterations=PSO_ITERATIONS),
        )
        results["PSO"].append((c.trace[budget - 1], time.perf_counter() - t0, c.trace[:budget]))

        c = Counted(problem)
        popsize = 4  # scipy's population = popsize * D = 28 members
        t0 = time.perf_counter()
        differential_evolution(
            lambda x, c=c: c(x.T), PARAM_BOUNDS, popsize=popsize, maxiter=10_000, tol=0.0,
            polish=False, vectorized=True, updating="deferred", rng=np.random.default_rng(seed),
            callback=lambda *a, c=c: len(c.trace) >= budget,
        )  # fmt: skip
        tr = c.trace[:budget] + [c.trace[-1]] * max(0, budget - len(c.trace))
        results["DE"].append((tr[budget - 1], time.perf_counter() - t0, tr))

        c = Counted(problem)
        rng = np.random.default_rng(seed)
        t0 = time.perf_counter()
        c(PARAM_BOUNDS[:, 0] + rng.random((budget, d)) * np.ptp(PARAM_BOUNDS, axis=1))
        results["random"].append((c.trace[-1], time.perf_counter() - t0, c.trace))

    best = min(r[0] for rs in results.values() for r in rs)
    rows = []
    for name, rs in results.items():
        costs = [r[0] for r in rs]
        reach = []
        for _, _, tr in rs:  # evaluations until within 1 % of the best found by any method
            hit = np.flatnonzero(np.array(tr) <= best * 1.01)
            reach.append(int(hit[0]) + 1 if len(hit) else None)
        n_hit = sum(r is not None for r in reach)
        med_reach = statistics.median([r for r in reach if r is not None]) if n_hit else None
        rows.append(
            f"| {name} | {statistics.median(costs):.5f} | {min(costs):.5f} | {max(costs):.5f} | "
            f"{statistics.median(costs) / statistics.median([r[0] for r in results['PSO']]):.3f}"
            f" | {n_hit}/{len(rs)} | {med_reach if med_reach else '-'} | "
            f"{statistics.median([r[1] for r in rs]):.2f} |"
        )
    body = "\n".join(
        [
            f"One-step gait cost, {budget} evaluations per run ({PSO_PARTICLES} particles x "
            f"({PSO_ITERATIONS} + 1) for the PSO; scipy `differential_evolution` best1bin, "
            f"population 28, deferred updating, no polish; uniform random search), seeds "
            f"{list(SEEDS)}. Best cost found by any run: {best:.5f}.",
            "",
            "| optimizer | median best cost | min | max | median / PSO median | runs within 1 % "
            "of best | median evaluations to get there | median wall time [s] |",
            "|---|---|---|---|---|---|---|---|",
            *rows,
        ]
    )
    print(body)
    write_section("optimizer_compare", "Gait: PSO vs differential evolution "
                  "(`benchmarks/optimizer_compare.py`)", body)  # fmt: skip


if __name__ == "__main__":
    main()
