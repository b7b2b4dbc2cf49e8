"""Design of the correction parameters on a preset, on training seeds only (SPEC §2).

The paper leaves the FLC's scaling factors (S_e, S_de, S_u) open, and the baselines' gains
(IVF Gamma, TSM K_t and a) too. For a fair comparison every correction gets the same procedure:

1. run plain TDC on the training seeds (default 1000-1004, never the evaluation seeds 0..N-1);
2. for each candidate of a correction's grid, run it on the same training seeds;
3. keep the candidates with no failure whose mean torque total variation is at most
   ``tv_budget`` times TDC's (the chattering limit: 1.2 = "no more than 20 % extra");
4. choose the one with the smallest mean RMS error of the joint under test.

The grids are in :data:`GRIDS`; ``tdcflc tune`` runs this and prints the table.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from tdcflc.errors import ParameterError
from tdcflc.sim import experiments as ex

TRAIN_SEEDS: tuple[int, ...] = (1000, 1001, 1002, 1003, 1004)

GRIDS: dict[str, list[dict[str, float]]] = {
    "tdc-ivf": [{"ivf_gain": g} for g in (10, 20, 30, 50, 75, 100, 125, 150, 175, 200, 250, 300)],
    "tdc-tsm": [
        {"tsm_gain": g, "tsm_power": a}
        for g, a in itertools.product((10, 20, 50, 75, 100, 150, 200, 300), (0.5, 0.75, 0.9))
    ],
    "tdc-flc": [
        {"flc_u_scale": su, "flc_s_scale": se, "flc_ds_scale": se * r}
        for su, se, r in itertools.product(
            (30, 100, 300, 1000, 2000, 3000, 5000),
            (1.0, 3.0, 10.0, 30.0, 50.0, 100.0, 200.0, 300.0),
            (0.1, 1.0),
        )
    ],
}
"""Candidates per correction (fields of :class:`tdcflc.control.CorrectionDesign`)."""


@dataclass(frozen=True)
class _Job:
    preset: str
    setting: str
    controller: str
    params: tuple[tuple[str, float], ...]
    seed: int


def _design(params):
    CorrectionDesign = ex.need("tdcflc.control", "CorrectionDesign")
    return CorrectionDesign(**dict(params))


def _run(job: _Job) -> tuple[float, float, bool]:
    prep = ex.prepare(job.preset, False)
    design = _design(job.params)
    make_controller = ex.need("tdcflc.control", "make_controller")

    def factory(name, n, **kw):
        kw.pop("design", None)
        return make_controller(name, n, design=design, **kw)

    r = ex.run_case(prep, job.setting, job.controller, job.seed, factory=factory)
    if not r.complete:
        return math.nan, math.nan, False
    j = prep.preset.test_joints[0]
    m = r.metrics([j])[j]
    return m["rms_error_rad"], m["torque_tv_nm"], True


def tune(
    preset: str = "paper-ankle",
    setting: str = "mbar-model",
    *,
    controllers: Sequence[str] = ("tdc-ivf", "tdc-tsm", "tdc-flc"),
    seeds: Sequence[int] = TRAIN_SEEDS,
    tv_budget: float = 1.2,
    jobs: int = 2,
    progress: bool = True,
) -> dict:
    """Grid-search each correction on ``seeds``; returns the table and the chosen parameters."""
    if tv_budget <= 0:
        raise ParameterError(f"tv_budget must be > 0, got {tv_budget!r}")
    ex.get_preset(preset).setting(setting)
    for c in controllers:
        if c not in GRIDS:
            raise ParameterError(f"no grid for controller {c!r}; valid: {', '.join(GRIDS)}")
    if not seeds or min(seeds) < 0:
        raise ParameterError(f"seeds must be non-negative and not empty, got {seeds!r}")
    jobs_list = [_Job(preset, setting, "tdc", (), s) for s in seeds]
    keys = []
    for c in controllers:
        for p in GRIDS[c]:
            params = tuple(sorted(p.items()))
            keys.append((c, params))
            jobs_list += [_Job(preset, setting, c, params, s) for s in seeds]
    with ProcessPoolExecutor(max_workers=int(jobs)) as pool:
        out = list(
            tqdm(pool.map(_run, jobs_list, chunksize=4), total=len(jobs_list), disable=not progress)
        )
    n = len(seeds)
    base = np.array(out[:n], dtype=float)
    tdc_rms, tdc_tv = float(np.mean(base[:, 0])), float(np.mean(base[:, 1]))
    table, chosen = [], {}
    for i, (c, params) in enumerate(keys):
        block = out[n * (i + 1) : n * (i + 2)]
        ok = all(b[2] for b in block)
        rms = float(np.mean([b[0] for b in block])) if ok else math.nan
        tv = float(np.mean([b[1] for b in block])) if ok else math.nan
        row = {
            "controller": c,
            "params": dict(params),
            "all_complete": ok,
            "rms_ratio": rms / tdc_rms if ok else math.nan,
            "tv_ratio": tv / tdc_tv if ok else math.nan,
        }
        row["admissible"] = bool(ok and row["tv_ratio"] <= tv_budget)
        table.append(row)
        if row["admissible"] and (c not in chosen or row["rms_ratio"] < chosen[c]["rms_ratio"]):
            chosen[c] = row
    return {
        "preset": preset,
        "setting": setting,
        "seeds": list(seeds),
        "tv_budget": tv_budget,
        "tdc": {"rms_rad": tdc_rms, "tv_nm": tdc_tv},
        "table": table,
        "chosen": chosen,
    }


def chosen_design(result: dict):
    """A CorrectionDesign holding the chosen parameters of every tuned correction."""
    CorrectionDesign = ex.need("tdcflc.control", "CorrectionDesign")
    fields = {}
    for row in result["chosen"].values():
        fields.update(row["params"])
    return dataclasses.replace(CorrectionDesign(), **fields)
