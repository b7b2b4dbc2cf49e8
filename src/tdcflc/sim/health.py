"""The plant's health: does the simulated robot do what the plan says? (docs/sim.md, "The
physical plant")

A controller comparison means something only if the physics under it is right: the support foot
carries the load, the swing foot clears the floor, the joints that should follow the plan do, and
dry friction sticks when it should. :func:`plant_health` measures these on one run; the targets
of :class:`HealthTargets` say when a run (or a setting) fails them. Every figure is per run, from
the logged ticks:

Loads are judged by the body weight W (``weight_n``: the model's total mass times |gravity|),
so that robots of any size are judged alike (issue 22): a foot is *loaded* when its normal
force is at least ``HealthTargets.loaded_share`` W (25 %, ``loaded_threshold_n``), a swing foot
*in contact* when it carries more than ``swing_contact_share`` W (5 %,
``swing_contact_threshold_n``); neither threshold goes below ``contact_threshold_n`` (1 N).

- ``support_loaded_fraction``: of the single-support ticks, the fraction on which the stance
  foot is loaded (the target ``support_loaded_min``); the same number as
  ``stance_loaded_fraction``, kept under both names. None for a run without single support;
- ``double_loaded_fraction``: of the double-support ticks, the fraction on which both feet are
  loaded, reported apart and judged by no target: in double support the load moves from one
  foot to the other (a foot just put down, or about to lift, carries less than a quarter of the
  weight by design), and the load split of the closed chain is not something joint-space
  control sets (whole-body walk under TDC-FLC: 0.74, docs/sim.md);
- ``swing_contact_fraction``: of the single-support ticks, the fraction on which the swing foot
  is in contact (it should be in the air);
- ``clearance_fraction``: per single-support phase, the highest swing-sole height reached over
  the planned one; the smallest over the phases (``swing_clearance_m``: the achieved heights;
  a sole's height is its lowest point, :class:`SoleHeights`);
- ``servo_rms_max_rad`` / ``servo_rms_mean_rad``: RMS tracking error of the joints held by the
  servo (those not under test), the worst and the mean;
- per joint under test: ``reversal_rate``, the fraction of ticks on which the joint's motion
  reverses (a tick whose velocity, outside the stick band ``|qd| <= stick_velocity_rad_s``,
  has the opposite sign of the last such tick), next to ``reference_reversal_rate`` (the same
  count on the reference velocity) and the raw ``sign_change_rate`` (consecutive ticks of
  opposite velocity sign, stick-band creep included); ``stick_fraction``, the fraction of ticks
  on which the joint's dry friction sticks: the friction constraint's torque is inside its
  bound (|f| < (1 - 1e-3) F_c), or, for an explicit Coulomb torque, |qd| <= the stick band.

The stick band (1 mrad/s by default) is far below anything a servo can measure (one MX-28
encoder count per 1 ms tick is 1.5 rad/s): inside it a stuck joint's velocity is the friction
constraint's creep (of order 1e-5-1e-4 rad/s), whose sign means nothing.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from tdcflc.errors import ParameterError, check_positive
from tdcflc.robot.feet import sole_boxes
from tdcflc.robot.support import per_side
from tdcflc.sim.health_counts import (
    DOUBLE,
    LEFT,
    RIGHT,
    HealthCounts,
    failed_targets,
    health_figures,
    load_thresholds,
    phases,
    reversal_count,
    reversal_rate,
    sign_change_rate,
    swing_peaks,
)
from tdcflc.sim.kernels import lowest_point_z
from tdcflc.sim.result import SimResult


def darwin_sole_geoms() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Our DARWIN's (left, right) sole geoms, from ``tdcflc.robot.darwin()`` (the default of
    :class:`SoleHeights`; also the module attribute ``SOLE_GEOMS``, computed on first use)."""
    from tdcflc.robot.shipped import darwin

    r = darwin()
    return r.sole("left").geoms, r.sole("right").geoms


def __getattr__(name: str) -> object:
    if name == "SOLE_GEOMS":
        return darwin_sole_geoms()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "DOUBLE", "LEFT", "RIGHT", "HealthCounts", "HealthTargets", "SoleHeights", "failed_targets",
    "health_figures", "load_thresholds", "phases", "plant_health", "reversal_count",
    "reversal_rate", "run_sole_heights", "sign_change_rate", "summarize_health", "swing_peaks",
]  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class HealthTargets:
    """What a healthy run of a preset must show (docs/sim.md, "The physical plant")."""

    servo_rms_max_rad: float = 1e-3
    """Servo-held joints: RMS error at most this [rad]."""
    clearance_min_fraction: float = 0.8
    """Swing clearance: at least this fraction of the planned peak, in every single support."""
    support_loaded_min: float = 0.97
    """Stance foot loaded on at least this fraction of the single-support ticks, under
    disturbance."""
    support_loaded_min_nominal: float = 0.99
    """The same without any disturbance (the nominal run)."""
    contact_threshold_n: float = 1.0
    """The least normal force [N] that counts as load or as contact, whatever the shares give
    (a floor under ``loaded_share`` and ``swing_contact_share`` for a very light model)."""
    stick_velocity_rad_s: float = 1e-3
    """Stick band of the velocity-reversal count [rad/s] (module doc)."""
    loaded_share: float = 0.25
    """A support foot is *loaded* when it carries at least this share of the body weight
    (issue 22: robots of any size judged alike)."""
    swing_contact_share: float = 0.05
    """A swing foot is *in contact* when it carries more than this share of the body weight
    (DARWIN: 1.43 N; docs/sim.md)."""

    def __post_init__(self) -> None:
        for name in ("servo_rms_max_rad", "contact_threshold_n", "stick_velocity_rad_s"):
            check_positive(name, getattr(self, name))
        for name in (
            "clearance_min_fraction",
            "support_loaded_min",
            "support_loaded_min_nominal",
            "loaded_share",
            "swing_contact_share",
        ):
            v = check_positive(name, getattr(self, name))
            if v > 1.0:
                raise ParameterError(f"{name} is a fraction in (0, 1], got {v!r}")

    def to_json(self) -> dict:
        return asdict(self)


class SoleHeights:
    """Heights [m] of each foot's sole, at its lowest point, for a series of qpos.

    ``soles``: (left, right) sole geoms, each side one name or several (None: our DARWIN's;
    :meth:`for_robot` gives any robot's). A foot's height is the lowest point of its sole
    boxes (:func:`tdcflc.robot.feet.sole_boxes`: a box exactly, ``z - sum_i |R[2, i]| half_i``;
    another shape by its bounding box), the least over the foot's geoms: the same function
    (:func:`tdcflc.sim.kernels.lowest_point_z`) as the loop's own log.
    """

    def __init__(self, model: mujoco.MjModel, soles=None):
        soles = darwin_sole_geoms() if soles is None else soles
        try:
            self.soles = per_side(soles)
        except (ParameterError, TypeError):
            raise ParameterError(
                f"soles must be (left, right) sole geoms, each one name or several; got {soles!r}"
            ) from None
        missing = [
            g for side in self.soles for g in side
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) < 0
        ]  # fmt: skip
        if missing:
            raise ParameterError(
                f"the model has no sole geoms {missing} (soles={self.soles}); health needs them"
            )
        n = max(len(g) for g in self.soles)
        self._feet = np.full((2, n), -1, dtype=np.int64)
        self._box = np.zeros((2 * n, 6))
        for f, side in enumerate(self.soles):
            ids, boxes = sole_boxes(model, side)
            self._feet[f, : ids.size] = ids
            self._box[f * n : f * n + ids.size] = boxes
        self.model = model
        self.data = mujoco.MjData(model)

    @classmethod
    def for_robot(cls, model: mujoco.MjModel, robot) -> SoleHeights:
        """The sole heights of ``robot`` (a :class:`tdcflc.robot.Robot`) in ``model`` (one of
        its models): its sole geoms ``robot.sole(side).geoms``."""
        return cls(model, soles=(robot.sole("left").geoms, robot.sole("right").geoms))

    @property
    def weight_n(self) -> float:
        """The model's body weight [N]: ``body_subtreemass[0] * |gravity|`` (everything in the
        model that has mass)."""
        return float(self.model.body_subtreemass[0] * np.linalg.norm(self.model.opt.gravity))

    def __call__(self, qpos: np.ndarray) -> np.ndarray:
        """(T, 2) heights of the left and right sole for qpos (T, nq)."""
        q = np.asarray(qpos, dtype=float)
        out = np.empty((q.shape[0], 2))
        d = self.data
        for k, qk in enumerate(q):
            d.qpos[:] = qk
            mujoco.mj_kinematics(self.model, d)
            out[k, 0] = lowest_point_z(d.geom_xpos, d.geom_xmat, self._feet, self._box, 0)
            out[k, 1] = lowest_point_z(d.geom_xpos, d.geom_xmat, self._feet, self._box, 1)
        return out


def run_sole_heights(result: SimResult, sole_heights: SoleHeights) -> np.ndarray:
    """(n_done, 2) sole heights [m] of a run: the loop's own (MuJoCo's kinematics inside each
    step, ``result.sole_height_m``) where it logged them for these soles, ``sole_heights`` of
    the logged poses elsewhere (the same function of the same pose, so the same numbers)."""
    logged = result.sole_height_m
    if logged is None or result.feet != sole_heights.soles:
        return sole_heights(result.qpos)
    out = np.array(logged, dtype=float)
    gap = np.flatnonzero(np.isnan(out[:, 0]))
    if gap.size:
        out[gap] = sole_heights(result.qpos[gap])
    return out


def plant_health(
    result: SimResult,
    *,
    test_joints: Sequence[str],
    sole_heights: SoleHeights,
    planned_heights_m: np.ndarray,
    friction_nm: dict[str, float] | None = None,
    targets: HealthTargets | None = None,
    weight_n: float | None = None,
) -> dict:
    """The health figures of one run (module doc), JSON-able, with ``failed_targets``.

    ``planned_heights_m``: (T, 2) the planned sole heights on the control grid (the plan's
    kinematics); a phase cut by the run's end or a failure is compared up to there.
    ``friction_nm``: the sticking friction level F_c [N m] of
    each joint under test whose Coulomb friction is the constraint (others: explicit or none).
    ``weight_n``: the body weight [N] the load shares are of; default the weight of the model
    of ``sole_heights`` (:attr:`SoleHeights.weight_n`: its total mass times |gravity|).
    """
    result.require_logs("plant_health")
    t = targets or HealthTargets()
    w = sole_heights.weight_n if weight_n is None else check_positive("weight_n", weight_n)
    loaded_n, touch_n = load_thresholds(t, w)
    sup = np.asarray(result.support_planned)
    force = np.asarray(result.foot_force_n)
    loaded = force >= loaded_n
    both = loaded[:, 0] & loaded[:, 1]
    double = sup == DOUBLE
    single = (sup == LEFT) | (sup == RIGHT)
    stance_loaded = np.where(sup == LEFT, loaded[:, 0], loaded[:, 1])
    touching = force > touch_n
    swing_touch = np.where(sup == LEFT, touching[:, 1], touching[:, 0])
    names = result.joint_names
    e = result.error
    servo = [i for i, j in enumerate(names) if j not in set(test_joints)]
    rms = np.sqrt(np.mean(e[:, servo] ** 2, axis=0)) if servo and result.n_done else None
    band = t.stick_velocity_rad_s
    friction_nm = dict(friction_nm or {})
    joints = {}
    for j in test_joints:
        i = result.index(j)
        qd = result.qd[:, i]
        fc = friction_nm.get(j, 0.0)
        if fc > 0:
            stick = int(np.count_nonzero(np.abs(result.coulomb[:, i]) < (1.0 - 1e-3) * fc))
        else:
            stick = int(np.count_nonzero(np.abs(qd) <= band))
        v = np.asarray(qd, dtype=float)
        joints[j] = {
            "reversals": reversal_count(qd, band),
            "sign_changes": int(np.count_nonzero(np.sign(v[1:]) * np.sign(v[:-1]) < 0)),
            "sticks": stick,
        }
    counts = HealthCounts(
        n_ticks=int(sup.size),
        n_single=int(np.count_nonzero(single)),
        n_stance_loaded=int(np.count_nonzero(stance_loaded & single)),
        n_double=int(np.count_nonzero(double)),
        n_both_loaded=int(np.count_nonzero(both & double)),
        n_swing_touch=int(np.count_nonzero(swing_touch & single)),
        swing_peaks_m=swing_peaks(run_sole_heights(result, sole_heights), sup),
        servo_rms_rad=rms,
        joints=joints,
    )
    return health_figures(
        counts, result, test_joints=test_joints, planned_heights_m=planned_heights_m,
        targets=t, weight_n=w,
    )  # fmt: skip


def summarize_health(runs: Sequence[dict]) -> dict | None:
    """Over the health dicts of several runs: mean, min and max of every number, and the runs
    that miss each target (``failed_targets``: target -> number of runs)."""
    runs = [r for r in runs if r]
    if not runs:
        return None

    def stats(vals):
        v = [float(x) for x in vals if x is not None and math.isfinite(float(x))]
        if not v:
            return None
        return {"mean": float(np.mean(v)), "min": float(min(v)), "max": float(max(v))}

    out: dict = {}
    for key in (
        "support_loaded_fraction",
        "stance_loaded_fraction",
        "double_loaded_fraction",
        "swing_contact_fraction",
        "clearance_fraction",
        "servo_rms_max_rad",
        "servo_rms_mean_rad",
    ):
        out[key] = stats(r.get(key) for r in runs)
    joints = {}
    for j in runs[0].get("joints", {}):
        joints[j] = {
            k: stats(r["joints"][j][k] for r in runs if j in r.get("joints", {}))
            for k in (
                "reversal_rate",
                "reference_reversal_rate",
                "sign_change_rate",
                "stick_fraction",
            )
        }
    out["joints"] = joints
    failed: dict[str, int] = {}
    for r in runs:
        for name in r.get("failed_targets", []):
            failed[name] = failed.get(name, 0) + 1
    out["failed_targets"] = failed
    out["n_runs"] = len(runs)
    return out
