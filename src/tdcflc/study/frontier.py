"""The accuracy/chattering trade-off of a correction family: its Pareto frontier, the RMS error at
a matched torque total variation, and paired comparisons of two families over seeds.

A *design* is one parameter set of one family, scored on the same seeds as every other design:
per seed the RMS position error [rad] of the joint under test and its torque total variation TV
[N m] (:class:`DesignScores`). Only designs whose every run completed are scored.

- **Frontier.** The designs that no other design of the family beats in both mean TV and mean
  RMS (both minimised), sorted by increasing mean TV, hence decreasing mean RMS
  (:func:`pareto_indices`, :func:`frontier`).
- **Matched TV, per seed** (:func:`rms_at_tv`). At a target mean TV T between two neighbours a, b
  of the frontier (TV_a <= T <= TV_b, mean TVs), the weight w = (T - TV_a) / (TV_b - TV_a) is the
  same for every seed, and the RMS of seed i is interpolated geometrically:
  rms_i(T) = rms_a,i^(1 - w) rms_b,i^w (linear in log RMS, since RMS spans decades along a
  frontier while TV spans a factor of a few). So the interpolated design is matched on the mean
  TV, and each seed keeps its own pairing. No extrapolation: T outside the frontier's TV range is
  refused.
- **Paired comparison** (:func:`paired_ratio`). Family A over family B at T: the per-seed ratios
  r_i = rms_A,i(T) / rms_B,i(T), their geometric mean exp(mean log r) and a Student t-interval on
  mean log r over the n seeds (n - 1 degrees of freedom), mapped back by exp; and how many seeds
  favour each family.
- **Common range** (:func:`common_tv_range`): the mean-TV interval every frontier covers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from tdcflc.errors import ParameterError


@dataclass(frozen=True, eq=False)
class DesignScores:
    """Per-seed scores of one design.

    Attributes:
        label: a name for messages and files.
        rms_rad: (n_seeds,) RMS position error of the joint under test [rad], > 0.
        tv_nm: (n_seeds,) torque total variation [N m], >= 0.
        params: the design (JSON-able), carried along.
    """

    label: str
    rms_rad: np.ndarray
    tv_nm: np.ndarray
    params: Mapping | None = None

    def __post_init__(self) -> None:
        rms = np.array(self.rms_rad, dtype=float)
        tv = np.array(self.tv_nm, dtype=float)
        if rms.ndim != 1 or rms.shape != tv.shape or rms.size == 0:
            raise ParameterError(
                f"design {self.label!r}: rms_rad and tv_nm must be non-empty 1-D arrays of equal "
                f"length (one value per seed), got shapes {rms.shape} and {tv.shape}"
            )
        if not (np.all(np.isfinite(rms)) and np.all(np.isfinite(tv))):
            raise ParameterError(
                f"design {self.label!r}: rms_rad and tv_nm must be finite (a design with a failed "
                "run is not scored)"
            )
        if np.any(rms <= 0.0) or np.any(tv < 0.0):
            raise ParameterError(f"design {self.label!r}: rms_rad must be > 0 and tv_nm >= 0")
        rms.flags.writeable = False
        tv.flags.writeable = False
        object.__setattr__(self, "rms_rad", rms)
        object.__setattr__(self, "tv_nm", tv)

    @property
    def n_seeds(self) -> int:
        return int(self.rms_rad.size)

    @property
    def mean_rms_rad(self) -> float:
        return float(self.rms_rad.mean())

    @property
    def mean_tv_nm(self) -> float:
        return float(self.tv_nm.mean())

    def to_json(self) -> dict:
        return {
            "label": self.label,
            "params": None if self.params is None else dict(self.params),
            "mean_rms_rad": self.mean_rms_rad,
            "mean_tv_nm": self.mean_tv_nm,
            "rms_rad": self.rms_rad.tolist(),
            "tv_nm": self.tv_nm.tolist(),
        }

    @classmethod
    def from_json(cls, d: Mapping) -> DesignScores:
        try:
            return cls(d["label"], d["rms_rad"], d["tv_nm"], d.get("params"))
        except (KeyError, TypeError) as exc:
            raise ParameterError(
                f"design scores need label, rms_rad, tv_nm (and params), got {d!r}"
            ) from exc


def pareto_indices(tv_nm: Sequence[float], rms_rad: Sequence[float]) -> list[int]:
    """Indices of the non-dominated (TV, RMS) points (both minimised), by increasing TV.

    A point is kept when every point with a TV at most its own has a larger RMS; of equal points
    the first is kept. The result has strictly increasing TV and strictly decreasing RMS.
    """
    tv = np.asarray(tv_nm, dtype=float)
    rms = np.asarray(rms_rad, dtype=float)
    if tv.shape != rms.shape or tv.ndim != 1:
        raise ParameterError(
            f"tv_nm and rms_rad must be 1-D of equal length, got {tv.shape}, {rms.shape}"
        )
    if not (np.all(np.isfinite(tv)) and np.all(np.isfinite(rms))):
        raise ParameterError("tv_nm and rms_rad must be finite")
    order = sorted(range(tv.size), key=lambda i: (tv[i], rms[i], i))
    out: list[int] = []
    best = math.inf
    for i in order:
        if rms[i] < best:
            out.append(i)
            best = float(rms[i])
    return out


def _same_seeds(designs: Sequence[DesignScores]) -> None:
    sizes = sorted({d.n_seeds for d in designs})
    if len(sizes) > 1:
        raise ParameterError(f"all designs must be scored on the same seeds; got sizes {sizes}")


def frontier(designs: Sequence[DesignScores]) -> tuple[DesignScores, ...]:
    """The frontier designs of a family, by increasing mean TV."""
    if not designs:
        raise ParameterError("a frontier needs at least one scored design")
    _same_seeds(designs)
    idx = pareto_indices([d.mean_tv_nm for d in designs], [d.mean_rms_rad for d in designs])
    return tuple(designs[i] for i in idx)


def _check_front(front: Sequence[DesignScores]) -> np.ndarray:
    if not front:
        raise ParameterError("the frontier is empty")
    _same_seeds(front)
    tvs = np.array([d.mean_tv_nm for d in front])
    if np.any(np.diff(tvs) <= 0.0):
        raise ParameterError(
            "the frontier must be sorted by strictly increasing mean TV (use frontier())"
        )
    return tvs


def interpolation_weight(front: Sequence[DesignScores], tv_nm: float) -> tuple[int, float]:
    """(j, w): the target mean TV lies between frontier designs j and j + 1 with weight w on
    j + 1 (module doc). One design: (0, 0.0) at its own TV only."""
    tvs = _check_front(front)
    t = float(tv_nm)
    span = tvs[-1] - tvs[0]
    tol = 1e-12 * max(abs(tvs[-1]), 1.0)
    if not (math.isfinite(t) and tvs[0] - tol <= t <= tvs[-1] + tol):
        raise ParameterError(
            f"tv_nm = {tv_nm!r} is outside the frontier's mean TV range "
            f"[{tvs[0]:.9g}, {tvs[-1]:.9g}] N m (no extrapolation)"
        )
    if len(front) == 1 or span == 0.0:
        return 0, 0.0
    j = int(np.clip(np.searchsorted(tvs, t, side="right") - 1, 0, len(tvs) - 2))
    w = (t - tvs[j]) / (tvs[j + 1] - tvs[j])
    return j, float(min(max(w, 0.0), 1.0))


def rms_at_tv(front: Sequence[DesignScores], tv_nm: float) -> np.ndarray:
    """Per-seed RMS [rad] along ``front`` at mean TV ``tv_nm`` [N m]:
    rms_a^(1 - w) rms_b^w with the weight w of :func:`interpolation_weight`."""
    j, w = interpolation_weight(front, tv_nm)
    if w == 0.0:
        return front[j].rms_rad.copy()
    if w == 1.0:
        return front[j + 1].rms_rad.copy()
    return np.exp((1.0 - w) * np.log(front[j].rms_rad) + w * np.log(front[j + 1].rms_rad))


def mean_rms_at_tv(front: Sequence[DesignScores], tv_nm: float) -> float:
    """Mean over seeds of :func:`rms_at_tv` [rad] (the frontier curve at ``tv_nm``)."""
    return float(rms_at_tv(front, tv_nm).mean())


@dataclass(frozen=True, eq=False)
class PairedRatio:
    """RMS of family A over family B at one matched mean TV, paired by seed."""

    tv_nm: float
    ratios: np.ndarray
    """Per seed, rms_A / rms_B."""
    geometric_mean: float
    ci_low: float
    ci_high: float
    confidence: float
    a_better_seeds: int
    """Seeds with ratio < 1."""
    b_better_seeds: int
    """Seeds with ratio > 1."""

    @property
    def n_seeds(self) -> int:
        return int(self.ratios.size)

    def to_json(self) -> dict:
        finite = math.isfinite(self.ci_low) and math.isfinite(self.ci_high)
        return {
            "tv_nm": self.tv_nm,
            "ratio_geometric_mean": self.geometric_mean,
            "ci": [self.ci_low, self.ci_high] if finite else None,
            "confidence": self.confidence,
            "n_seeds": self.n_seeds,
            "a_better_seeds": self.a_better_seeds,
            "b_better_seeds": self.b_better_seeds,
            "ratios": self.ratios.tolist(),
            # a t-interval over the held-out seeds of fixed designs: the design's own doubt
            # is the benchmark's (tdcflc.study.uncertainty, "tuning_repeats")
            "uncertainty_sources": ["heldout_seeds"],
        }


def paired_summary(
    rms_a: np.ndarray, rms_b: np.ndarray, *, tv_nm: float, confidence: float = 0.95
) -> PairedRatio:
    """The paired summary of per-seed RMS values of A and B (equal length, > 0) at ``tv_nm``:
    geometric mean of a / b and the Student t-interval of mean log(a / b), n - 1 degrees of
    freedom. With one seed there is no interval: (0, inf), written as ``ci: null``."""
    if not 0.0 < confidence < 1.0:
        raise ParameterError(f"confidence must be in (0, 1), got {confidence!r}")
    ra, rb = np.asarray(rms_a, dtype=float), np.asarray(rms_b, dtype=float)
    if ra.shape != rb.shape or ra.ndim != 1 or ra.size == 0:
        raise ParameterError(
            "the two families must be scored on the same seeds, got shapes "
            f"{ra.shape} and {rb.shape}"
        )
    if not (np.all(ra > 0.0) and np.all(rb > 0.0)):
        raise ParameterError("paired RMS values must be finite and > 0")
    lr = np.log(ra) - np.log(rb)
    n = lr.size
    m = float(lr.mean())
    if n > 1:
        se = float(lr.std(ddof=1)) / math.sqrt(n)
        half = float(stats.t.ppf(0.5 + confidence / 2.0, n - 1)) * se
    else:
        half = math.inf
    return PairedRatio(
        tv_nm=float(tv_nm),
        ratios=np.exp(lr),
        geometric_mean=math.exp(m),
        ci_low=math.exp(m - half),
        ci_high=math.exp(m + half),
        confidence=float(confidence),
        a_better_seeds=int(np.sum(lr < 0.0)),
        b_better_seeds=int(np.sum(lr > 0.0)),
    )


def paired_ratio(
    front_a: Sequence[DesignScores],
    front_b: Sequence[DesignScores],
    tv_nm: float,
    *,
    confidence: float = 0.95,
) -> PairedRatio:
    """Family A over family B at matched mean TV ``tv_nm``, paired by seed (module doc):
    :func:`paired_summary` of the two :func:`rms_at_tv`."""
    return paired_summary(
        rms_at_tv(front_a, tv_nm), rms_at_tv(front_b, tv_nm), tv_nm=tv_nm, confidence=confidence
    )


def common_tv_range(*fronts: Sequence[DesignScores]) -> tuple[float, float] | None:
    """(lo, hi) [N m], the mean-TV interval every frontier covers; None when they do not
    overlap."""
    if not fronts:
        raise ParameterError("common_tv_range needs at least one frontier")
    tvs = [_check_front(f) for f in fronts]
    lo = max(float(t[0]) for t in tvs)
    hi = min(float(t[-1]) for t in tvs)
    return (lo, hi) if lo <= hi else None
