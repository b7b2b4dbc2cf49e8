"""The plant-health figures from counts (:func:`health_figures`), and the counting functions
that both :func:`tdcflc.sim.health.plant_health` (from a run's logs) and the summary log
(:mod:`tdcflc.sim.online`, counted as the run goes) use; the figures' meaning is
:mod:`tdcflc.sim.health`'s module doc."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tdcflc.robot.support import SUPPORT_CODES

LEFT, RIGHT, DOUBLE = SUPPORT_CODES["left"], SUPPORT_CODES["right"], SUPPORT_CODES["double"]


def reversal_count(qd: np.ndarray, stick_band: float) -> int:
    """Reversals of motion in the velocity series ``qd`` (T,): sign changes between successive
    ticks outside the stick band ``|qd| <= stick_band`` (ticks inside it are skipped)."""
    v = np.asarray(qd, dtype=float)
    sign = np.sign(v[np.abs(v) > stick_band])
    return int(np.count_nonzero(sign[1:] != sign[:-1]))


def reversal_rate(qd: np.ndarray, stick_band: float) -> float:
    """:func:`reversal_count` per tick interval (T - 1); NaN for fewer than 2 ticks."""
    n = np.asarray(qd).size
    return reversal_count(qd, stick_band) / (n - 1) if n > 1 else math.nan


def sign_change_rate(qd: np.ndarray) -> float:
    """Fraction of tick intervals on which the velocity's sign changes (no stick band)."""
    v = np.asarray(qd, dtype=float)
    if v.size < 2:
        return math.nan
    return float(np.mean(np.sign(v[1:]) * np.sign(v[:-1]) < 0))


def phases(codes: np.ndarray, code: int) -> list[slice]:
    """The runs of consecutive ticks whose support code is ``code``, as slices."""
    on = np.asarray(codes) == code
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(np.int8), [0]])))
    return [slice(int(a), int(b)) for a, b in zip(edges[0::2], edges[1::2], strict=True)]


def swing_peaks(heights: np.ndarray, support: np.ndarray) -> list[float]:
    """Per single-support phase of ``support`` (codes, in time order), the highest swing-sole
    height [m] in ``heights`` (T, 2: left, right sole)."""
    out = []
    for code, swing in ((LEFT, 1), (RIGHT, 0)):
        for sl in phases(support, code):
            out.append((sl.start, float(heights[sl, swing].max())))
    return [h for _, h in sorted(out)]


def load_thresholds(t, weight_n: float) -> tuple[float, float]:
    """(loaded, swing-contact) thresholds [N] of the body weight ``weight_n`` (module doc)."""
    return (
        max(t.loaded_share * weight_n, t.contact_threshold_n),
        max(t.swing_contact_share * weight_n, t.contact_threshold_n),
    )


@dataclass(frozen=True, kw_only=True)
class HealthCounts:
    """What the health figures of a run are made of: tick counts, the swing peaks and the servo
    joints' RMS errors, from the logs (:func:`~tdcflc.sim.health.plant_health`) or counted as
    the run goes (the summary log, :mod:`tdcflc.sim.online`). ``joints``: per joint under test its
    ``reversals``, ``sign_changes`` and ``sticks`` (tick counts)."""

    n_ticks: int
    n_single: int
    n_stance_loaded: int
    n_double: int
    n_both_loaded: int
    n_swing_touch: int
    swing_peaks_m: list[float]
    servo_rms_rad: np.ndarray | None
    joints: dict


def health_figures(
    c: HealthCounts,
    result,
    *,
    test_joints: Sequence[str],
    planned_heights_m: np.ndarray,
    targets,
    weight_n: float,
) -> dict:
    """The dict of :func:`~tdcflc.sim.health.plant_health` from the counts ``c`` of
    ``result``'s run (its joint names, its planned support phases and its reference
    velocities, which are not logs)."""
    t = targets
    loaded_n, touch_n = load_thresholds(t, weight_n)
    ns = c.n_single
    # the support target judges the stance foot of single support (module doc): in double
    # support the load moves from one foot to the other, so a foot just put down or about to
    # lift carries less than the share by design; both feet's share there is reported apart
    out: dict = {
        "support_loaded_fraction": c.n_stance_loaded / ns if ns else None,
        "stance_loaded_fraction": c.n_stance_loaded / ns if ns else None,
        "double_loaded_fraction": c.n_both_loaded / c.n_double if c.n_double else None,
        "weight_n": float(weight_n),
        "loaded_threshold_n": float(loaded_n),
        "swing_contact_threshold_n": float(touch_n),
    }
    out["swing_contact_fraction"] = c.n_swing_touch / ns if ns else None
    sup = np.asarray(result.support_planned)[: c.n_ticks]
    achieved = c.swing_peaks_m
    peaks = swing_peaks(np.asarray(planned_heights_m)[: sup.size], sup)
    fractions = [a / p for a, p in zip(achieved, peaks, strict=True) if p > 0]
    out["swing_clearance_m"] = achieved
    out["planned_clearance_m"] = peaks
    out["clearance_fraction"] = float(min(fractions)) if fractions else None

    names = result.joint_names
    servo = [i for i, j in enumerate(names) if j not in set(test_joints)]
    if c.servo_rms_rad is not None:
        rms = c.servo_rms_rad
        w = int(np.argmax(rms))
        out["servo_rms_max_rad"] = float(rms[w])
        out["servo_rms_mean_rad"] = float(rms.mean())
        out["servo_worst_joint"] = names[servo[w]]
    else:
        out["servo_rms_max_rad"] = out["servo_rms_mean_rad"] = out["servo_worst_joint"] = None

    band = t.stick_velocity_rad_s
    n = c.n_ticks
    joints = {}
    for j in test_joints:
        i = result.index(j)
        cj = c.joints[j]
        joints[j] = {
            "reversal_rate": cj["reversals"] / (n - 1) if n > 1 else math.nan,
            "reference_reversal_rate": reversal_rate(np.asarray(result.qd_ref)[:n, i], band),
            "sign_change_rate": cj["sign_changes"] / (n - 1) if n > 1 else math.nan,
            "stick_fraction": cj["sticks"] / n if n else math.nan,
        }
    out["joints"] = joints
    out["failed_targets"] = failed_targets(out, t, nominal=False)
    return out


def failed_targets(h: dict, t, *, nominal: bool) -> list[str]:
    """Names of the targets the health figures ``h`` miss
    (:class:`~tdcflc.sim.health.HealthTargets`)."""
    bad = []
    need = t.support_loaded_min_nominal if nominal else t.support_loaded_min
    if h.get("support_loaded_fraction") is not None and h["support_loaded_fraction"] < need:
        bad.append("support_loaded")
    if (
        h.get("clearance_fraction") is not None
        and h["clearance_fraction"] < t.clearance_min_fraction
    ):
        bad.append("swing_clearance")
    if h.get("servo_rms_max_rad") is not None and h["servo_rms_max_rad"] > t.servo_rms_max_rad:
        bad.append("servo_tracking")
    return bad
