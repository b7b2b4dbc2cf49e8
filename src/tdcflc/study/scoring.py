"""Score correction designs on a set of seeds: per seed the RMS error and the torque total
variation of the joint under test (the inputs of :mod:`tdcflc.study.frontier`).

One :class:`RunJob` is one (design, seed) run of :func:`tdcflc.study.experiments.run_case` with
:func:`tdcflc.study.families.design_factory` (:func:`run_job` runs one in this process: the
reference). A :class:`DesignPool` scores a batch of them and returns the scores in job order, so
a score never depends on the number of workers: the project's is the sweep engine's
(:class:`tdcflc.sweep.pool.EnginePool`: the same executors and store as ``tdcflc sweep`` and
``tdcflc reproduce``), given by the caller (this layer does not import the engine). A design
with a failed run (fell, diverged) is not scored.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

from tdcflc.errors import ParameterError
from tdcflc.study import experiments as ex
from tdcflc.study.families import design_factory, design_key
from tdcflc.study.frontier import DesignScores
from tdcflc.study.robots import DARWIN, RobotRef


@dataclass(frozen=True)
class RunJob:
    """One run: ``controller`` with ``design`` (a JSON text, None = the preset's) on ``seed``."""

    preset: str
    setting: str
    controller: str
    design_json: str | None
    seed: int
    quick: bool = False
    robot: RobotRef = DARWIN
    """The robot of the run (the pool's: :class:`tdcflc.sweep.pool.EnginePool` ``robot``)."""


@dataclass(frozen=True)
class RunScore:
    """The joint under test's RMS error [rad] and torque TV [N m]; NaN unless complete."""

    status: str
    rms_rad: float
    tv_nm: float

    @property
    def complete(self) -> bool:
        return self.status == "complete"


def run_job(job: RunJob) -> RunScore:
    """Run one job in this process, directly (the reference the engine's scores are checked
    against)."""

    prep = ex.prepare(job.preset, job.quick, job.robot)
    design = None if job.design_json is None else json.loads(job.design_json)
    factory = design_factory(job.controller, design)
    r = ex.run_case(prep, job.setting, job.controller, job.seed, factory=factory, log="summary")
    if not r.complete:
        return RunScore(r.status, math.nan, math.nan)
    j = prep.preset.test_joints[0]
    m = r.metrics([j])[j]
    return RunScore(r.status, float(m["rms_error_rad"]), float(m["torque_tv_nm"]))


class DesignPool(Protocol):
    """What scores :class:`RunJob` batches: :class:`tdcflc.sweep.pool.EnginePool` (the sweep
    engine: its store, executors and rows), or anything with the same ``map``."""

    jobs: int
    """Worker processes (recorded in the design file)."""

    def map(self, jobs: Sequence[RunJob], bar=None) -> list[RunScore]:
        """The scores of ``jobs``, in job order; ``bar.update()`` once per job."""
        ...


def score_designs(
    pool: DesignPool,
    preset: str,
    setting: str,
    designs: Sequence[tuple[str, Mapping | None]],
    seeds: Sequence[int],
    *,
    quick: bool = False,
    bar=None,
) -> list[tuple[DesignScores | None, list[str]]]:
    """Each (controller, design) run on every seed: its :class:`DesignScores` (None when a run
    failed) and the statuses of its runs. The label is the controller name, ``params`` the
    design."""

    seeds = tuple(int(s) for s in seeds)
    if not seeds or min(seeds) < 0:
        raise ParameterError(f"seeds must be non-negative and not empty, got {seeds!r}")
    robot = getattr(pool, "robot", DARWIN)
    jobs = [
        RunJob(
            preset,
            setting,
            c,
            None if d is None else json.dumps(d, sort_keys=True),
            s,
            quick,
            robot,
        )
        for c, d in designs
        for s in seeds
    ]
    res = pool.map(jobs, bar)
    n = len(seeds)
    out = []
    for i, (c, d) in enumerate(designs):
        block = res[i * n : (i + 1) * n]
        statuses = [r.status for r in block]
        if all(r.complete for r in block):
            sc = DesignScores(c, [r.rms_rad for r in block], [r.tv_nm for r in block], d)
        else:
            sc = None
        out.append((sc, statuses))
    return out


class ScoreCache:
    """Scores already computed, by :func:`tdcflc.study.families.design_key` (the runs are
    deterministic, so a design met again is not run again)."""

    def __init__(self) -> None:
        self._scores: dict[str, tuple[DesignScores | None, list[str]]] = {}

    def __len__(self) -> int:
        return len(self._scores)

    def get(self, controller: str, design) -> tuple[DesignScores | None, list[str]] | None:
        return self._scores.get(design_key(controller, design))

    def put(self, controller: str, design, value) -> None:
        self._scores[design_key(controller, design)] = value

    def scored(self) -> list[DesignScores]:
        """Every scored design (no failed run), in the order first met."""
        return [v[0] for v in self._scores.values() if v[0] is not None]
