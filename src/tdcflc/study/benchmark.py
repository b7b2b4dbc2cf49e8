"""The benchmark comparison (issue 26): every family, the benchmark's included, tuned again in
independent repeats, its dense training-frontier designs scored on held-out seeds, and the
comparison with intervals over seeds and repeats (:mod:`tdcflc.study.uncertainty`).

1. For each repeat r (``BenchmarkBudget.repeats``), :func:`tdcflc.study.tuning.tune_section`
   with the repeat budget and ``pso_seed = r`` on the training seeds, for every family of
   :func:`tdcflc.study.declaration.benchmark_controllers` (IVF, TSM, FLC, PWL, ASMC, PNTSM).
2. From each repeat's training frontier, :func:`~tdcflc.study.uncertainty.select_dense` picks
   the designs nearest to ``n_dense`` TV targets over ``tv_range`` x the repeat's training TDC
   TV (training data only).
3. Those designs, plain TDC and the printed rule table at the paper's own scales
   (``tdc-flc-paper-scales``) run on the held-out seeds (default 2000-2099: never used by
   the tuner nor by ``tdcflc reproduce``).
4. :func:`~tdcflc.study.uncertainty.compare` for :data:`BENCHMARK_COMPARISONS`, with the
   hierarchical interval and the seed-only one beside it.

Every run goes through the ``pool`` (the sweep engine, :class:`tdcflc.sweep.pool.EnginePool`):
a rerun with the same store skips every run it holds, so a killed benchmark resumes.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from tdcflc.errors import ParameterError, SimulationError
from tdcflc.files import utc_timestamp
from tdcflc.progress import progress_bar
from tdcflc.study.declaration import BENCHMARK_COMPARISONS, benchmark_controllers
from tdcflc.study.families import design_key
from tdcflc.study.families import family_names as registered_families
from tdcflc.study.frontier import DesignScores, paired_summary
from tdcflc.study.scoring import DesignPool, score_designs
from tdcflc.study.tuning import TRAIN_SEEDS, TuneBudget, tune_section
from tdcflc.study.uncertainty import TV_RANGE, TV_RATIOS, compare, select_dense

SCHEMA = "tdcflc.benchmark"
BENCHMARK_SEEDS: tuple[int, ...] = tuple(range(2000, 2100))
"""100 held-out seeds used by nothing else (the tuner trains on 1000-1004, reproduce
evaluates on 0-19)."""

REPEAT_BUDGET = TuneBudget(
    seeds=TRAIN_SEEDS, tv_levels=(1.1, 1.5, 2.5), particles=8, iterations=5, starts=3
)
"""One repeat's tuning: 3 levels x 8 particles x 6 = 144 evaluations per family on 5 training
seeds (720 runs), a fifth of the design file's 768 evaluations (docs/study.md "The benchmark"
says what that costs)."""


@dataclass(frozen=True, kw_only=True)
class BenchmarkBudget:
    """What the benchmark runs.

    Attributes:
        repeats: independent tuning repeats per family (PSO seeds 0 .. repeats - 1), >= 1.
        tune: one repeat's :class:`TuneBudget` (its ``pso_seed`` is replaced by the repeat's).
        seeds: the held-out seeds (disjoint from ``tune.seeds``).
        n_dense: TV targets of the dense selection per repeat and family.
        tv_range: the common TV range, x TDC's (selection and integrated gap).
        tv_ratios: the matched-TV levels, x TDC's.
        n_boot: bootstrap draws.
    """

    repeats: int = 5
    tune: TuneBudget = REPEAT_BUDGET
    seeds: tuple[int, ...] = BENCHMARK_SEEDS
    n_dense: int = 16
    tv_range: tuple[float, float] = TV_RANGE
    tv_ratios: tuple[float, ...] = TV_RATIOS
    n_boot: int = 2000

    def __post_init__(self) -> None:
        if isinstance(self.repeats, bool) or not 1 <= int(self.repeats) <= 100:
            raise ParameterError(f"repeats must be an int in [1, 100], got {self.repeats!r}")
        seeds = tuple(int(s) for s in self.seeds)
        if len(seeds) < 2 or len(set(seeds)) != len(seeds) or min(seeds) < 0:
            raise ParameterError(f"seeds must be >= 2 distinct seeds >= 0, got {self.seeds!r}")
        if set(seeds) & set(self.tune.seeds):
            raise ParameterError(
                f"held-out seeds {sorted(set(seeds) & set(self.tune.seeds))} are training "
                "seeds of the tuning budget; valid: disjoint seeds"
            )
        object.__setattr__(self, "seeds", seeds)
        if isinstance(self.n_dense, bool) or not 2 <= int(self.n_dense) <= 200:
            raise ParameterError(f"n_dense must be an int in [2, 200], got {self.n_dense!r}")

    def to_json(self) -> dict:
        d = dataclasses.asdict(self)
        d["tune"] = self.tune.to_json()
        d["seeds"], d["tv_range"] = list(self.seeds), list(self.tv_range)
        d["tv_ratios"] = list(self.tv_ratios)
        return d


def check_families(names: Sequence[str] | None) -> tuple[str, ...]:
    """``names`` checked against the benchmark's families (None: all of them, declared order)."""
    valid = registered_families(benchmark=True)
    fams = tuple(c for c in benchmark_controllers() if c in valid) if names is None else names
    for c in fams:
        if c not in valid:
            raise ParameterError(f"unknown family {c!r}; valid: {', '.join(valid)}")
    return tuple(fams)


def run_benchmark(
    pool: DesignPool,
    preset: str = "paper-ankle",
    setting: str = "mbar-model",
    *,
    budget: BenchmarkBudget = BenchmarkBudget(),
    families: Sequence[str] | None = None,
    progress: bool = True,
) -> dict:
    """The benchmark's results (module doc; JSON-able, ``schema`` :data:`SCHEMA`)."""
    fams = check_families(families)
    t0 = time.perf_counter()
    repeats = []
    for r in range(int(budget.repeats)):
        b = dataclasses.replace(budget.tune, pso_seed=r)
        sec = tune_section(pool, preset, setting, b, family_names=fams, progress=progress)
        tdc_tv = float(sec["tdc"]["mean_tv_nm"])
        chosen = {
            c: [
                d["params"]
                for d in select_dense(
                    sec["families"][c]["frontier"],
                    tdc_tv,
                    n=budget.n_dense,
                    tv_range=budget.tv_range,
                )
            ]
            for c in fams
        }
        repeats.append({"pso_seed": r, "section": sec, "chosen": chosen})
    t_tune = time.perf_counter() - t0
    res = _heldout(pool, preset, setting, fams, [rep["chosen"] for rep in repeats], budget,
                   progress=progress)  # fmt: skip
    res["runs"] += _tuning_runs(budget, len(fams))
    res["wall_time_s"] = {"tuning": t_tune, "heldout": res.pop("wall_time_heldout_s")}
    res["training"] = [
        {"pso_seed": rep["pso_seed"]} | {k: rep["section"][k] for k in ("tdc", "defaults")}
        for rep in repeats
    ]
    return res


def carry_over(
    pool: DesignPool,
    source: Mapping,
    setting: str,
    *,
    seeds: Sequence[int] | None = None,
    n_boot: int | None = None,
    progress: bool = True,
) -> dict:
    """The designs of an earlier benchmark (``source``, its results) scored under another
    ``setting`` of its preset, untuned there (the torque-limited comparison: module doc), on
    ``seeds`` (default the source's held-out seeds). Same schema; ``carried_over_from`` says
    from where."""
    try:
        if source.get("schema") != SCHEMA:
            raise KeyError("schema")
        preset, src_setting = source["preset"], source["setting"]
        fams = tuple(source["families"])
        held = source["heldout"]
        n_rep = int(source["budget"]["repeats"])
        chosen = [
            {c: [d["params"] for d in held[c][r]] if r < len(held[c]) else [] for c in fams}
            for r in range(n_rep)
        ]
        b = dict(source["budget"])
    except (KeyError, TypeError, IndexError) as e:
        raise ParameterError(
            f"the carry-over source is not a benchmark result (schema {SCHEMA!r}; missing or "
            f"malformed {e})"
        ) from None
    if setting == src_setting:
        raise ParameterError(
            f"setting {setting!r} is the source benchmark's own; valid: another setting of "
            f"preset {preset!r}"
        )
    budget = BenchmarkBudget(
        repeats=n_rep,
        tune=TuneBudget.from_json(b["tune"]),
        seeds=tuple(b["seeds"] if seeds is None else seeds),
        n_dense=b["n_dense"],
        tv_range=tuple(b["tv_range"]),
        tv_ratios=tuple(b["tv_ratios"]),
        n_boot=b["n_boot"] if n_boot is None else n_boot,
    )
    res = _heldout(pool, preset, setting, fams, chosen, budget, progress=progress)
    res["wall_time_s"] = {"tuning": 0.0, "heldout": res.pop("wall_time_heldout_s")}
    res["carried_over_from"] = {
        "setting": src_setting,
        "created_utc": source.get("created_utc"),
        "command": source.get("command"),
        "note": f"designs tuned under {src_setting!r} (no torque limit) and run unchanged "
        f"under {setting!r}: carried over, not tuned under the limit",
    }
    res["training"] = source.get("training", [])
    return res


def _heldout(
    pool: DesignPool,
    preset: str,
    setting: str,
    fams: Sequence[str],
    chosen: Sequence[Mapping[str, Sequence[Mapping]]],
    budget: BenchmarkBudget,
    *,
    progress: bool,
) -> dict:
    """Steps 3-4 of the module doc: ``chosen`` (per repeat, family -> design params) and the
    references scored on ``budget.seeds`` under ``setting``, and the comparisons."""
    pairs = [(a, b) for a, b in BENCHMARK_COMPARISONS if a in fams and b in fams]
    batch: dict[str, tuple[str, Mapping | None]] = {}

    def add(c, d):
        batch.setdefault(design_key(c, d), (c, d))

    add("tdc", None)
    add("tdc-flc-paper-scales", None)
    for rep in chosen:
        for c in fams:
            for d in rep[c]:
                add(c, d)
    items = list(batch.items())
    t1 = time.perf_counter()
    with progress_bar(total=len(items) * len(budget.seeds), desc=f"benchmark held-out {setting}",
                      unit="run", disable=not progress) as bar:  # fmt: skip
        scored = score_designs(pool, preset, setting, [v for _, v in items], budget.seeds, bar=bar)
    t_held = time.perf_counter() - t1
    by_key = {k: s for (k, _), s in zip(items, scored, strict=True)}
    tdc, st = by_key[design_key("tdc", None)]
    if tdc is None:
        raise SimulationError(f"plain TDC failed on held-out seeds ({st}): it is the reference")
    held: dict[str, list[list[DesignScores]]] = {c: [] for c in fams}
    failed: dict[str, int] = {c: 0 for c in fams}
    for rep in chosen:
        for c in fams:
            ok = []
            for d in rep[c]:
                sc, _ = by_key[design_key(c, d)]
                if sc is None:
                    failed[c] += 1
                else:
                    ok.append(sc)
            held[c].append(ok)
    usable = {c: [r for r in reps if r] for c, reps in held.items()}
    usable = {c: r for c, r in usable.items() if r}
    pairs = [(a, b) for a, b in pairs if a in usable and b in usable]
    kw = dict(tv_ratios=budget.tv_ratios, tv_range=budget.tv_range, n_boot=budget.n_boot)
    return {
        "schema": SCHEMA,
        "created_utc": utc_timestamp(),
        "preset": preset,
        "setting": setting,
        "budget": budget.to_json(),
        "families": list(fams),
        "comparisons": [list(p) for p in pairs],
        "tdc": tdc.to_json(),
        "selected_per_repeat": {c: [len(rep[c]) for rep in chosen] for c in fams},
        "failed_designs": failed,
        "heldout": {c: [[d.to_json() for d in r] for r in reps] for c, reps in held.items()},
        "comparison": compare(usable, tdc, pairs, **kw),
        "comparison_seeds_only": compare(usable, tdc, pairs, include_repeats=False, **kw),
        "untuned": _untuned(by_key, tdc),
        "runs": len(items) * len(budget.seeds),
        "wall_time_heldout_s": t_held,
    }


def _tuning_runs(budget: BenchmarkBudget, n_families: int) -> int:
    per = budget.tune.evaluations_per_family * len(budget.tune.seeds)
    return int(budget.repeats) * (n_families * per + len(budget.tune.seeds))


def _untuned(by_key, tdc: DesignScores) -> dict:
    """The printed rule table at the paper's own scales against TDC (a seed-only interval: one
    design). The printed table at tuned scales (``tdc-flc-paper``) is reproduce's: the sweep's
    ``correction.design`` acts on tuned families only, so it does not run here."""
    out: dict = {}
    sc, _ = by_key[design_key("tdc-flc-paper-scales", None)]
    if sc is not None:
        out["tdc-flc-paper-scales"] = _vs_tdc(sc, tdc)
    return out


def _vs_tdc(sc: DesignScores, tdc: DesignScores) -> dict:
    p = paired_summary(sc.rms_rad, tdc.rms_rad, tv_nm=sc.mean_tv_nm).to_json()
    p.pop("ratios")
    return {
        **p,
        "tv_ratio": sc.mean_tv_nm / tdc.mean_tv_nm,
        "params": None if sc.params is None else dict(sc.params),
        "uncertainty_sources": ["heldout_seeds"],
    }


def per_run_s(result: Mapping, workers: int) -> float:
    """Measured wall time per run x workers [s] (the cost the budget estimate scales)."""
    wall = sum(result["wall_time_s"].values())
    return math.nan if not result["runs"] else wall * workers / result["runs"]
