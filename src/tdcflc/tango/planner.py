"""The online step planner: step intents in, joint references out, re-planned while a step runs.

Each accepted intent becomes a :class:`PlannedStep` (the swing foot, its target on the floor,
its start time), appended after the steps already planned. A step is three phases: the weight
shift (the ZMP reference moves to the stance sole's centre, minimum jerk, ``shift_s``), the
swing (the ZMP held there; the swing foot lifts, travels on a minimum-jerk path with the
height profile h 64 s^3 (1 - s)^3 of docs/gait.md, and lands flat, ``swing_s``) and the settle
(the ZMP back to between the feet, ``settle_s``). Whenever a step is added or an intent's
length is refined, the ZMP reference of every step not yet lifted is written anew; the preview
controller (:mod:`tdcflc.tango.preview`) sees the new reference over its horizon at its next
period, so the next step is planned while the current one runs. A swing's target is frozen at
lift-off.

Per preview period (``period_s``, 5 ms) the planner integrates the CoM (cart-table model,
exact under the held jerk), puts the torso over it (the torso at the standing height, upright,
offset from the CoM as in the standing pose), the feet where the plan says, and solves both
legs' IK (the closed form of :func:`tdcflc.gait.solve_leg_ik` on a robot with an analytic leg,
else ``Robot.leg_chain(side).solve`` warm-started from the last period) for the
period's control ticks at once. The joint velocity and acceleration references are backward
differences of the joint references.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from tdcflc.errors import ParameterError, check_positive
from tdcflc.gait.ik import solve_leg_ik
from tdcflc.robot.description import Robot
from tdcflc.tango.follower import Intent
from tdcflc.tango.leader import StepClass
from tdcflc.tango.preview import PreviewController

SIDES = ("left", "right")


@dataclass(frozen=True, kw_only=True)
class StepTiming:
    """Phase durations of one step [s] and the swing height [m]."""

    shift_s: float = 0.3
    swing_s: float = 0.5
    settle_s: float = 0.3
    swing_height_m: float = 0.015
    ocho_yaw_rad: float = 0.3
    max_length_m: float = 0.06
    crouch_m: float = 0.02
    """The torso is lowered by this much from the standing pose [m] before the dance (the
    standing pose's legs are almost straight: a foot could not reach a step)."""
    crouch_s: float = 0.4
    """The lowering's duration [s] (minimum jerk, from t = 0)."""
    rise_s: float | None = 0.1
    """The swing foot's rise to ``swing_height_m`` and its descent, each this long [s]
    (minimum jerk, held at the height between); None: the bump h 64 s^3 (1 - s)^3 over the
    whole swing (docs/gait.md), which reaches 5 mm of 15 only 22 % into the swing."""
    zmp_inset_m: float = 0.0
    """The single-support ZMP target, moved from the stance sole's centre towards the swing
    sole's by this much [m] (still inside the stance sole: less weight shift to do)."""

    def __post_init__(self) -> None:
        for name in ("shift_s", "swing_s", "settle_s", "swing_height_m", "max_length_m",
                     "crouch_s"):  # fmt: skip
            check_positive(name, getattr(self, name))
        if self.rise_s is not None and not 0 < self.rise_s <= 0.5 * self.swing_s:
            raise ParameterError(
                f"rise_s must be None or in (0, swing_s / 2] = (0, {0.5 * self.swing_s}] s, "
                f"got {self.rise_s!r}"
            )
        if not 0 <= self.zmp_inset_m < 0.05:
            raise ParameterError(f"zmp_inset_m must be in [0, 0.05) m, got {self.zmp_inset_m!r}")

    @property
    def step_s(self) -> float:
        return self.shift_s + self.swing_s + self.settle_s


@dataclass(kw_only=True)
class PlannedStep:
    """One step of the plan (mutable until its lift-off)."""

    intent: Intent
    swing: str
    start_s: float
    start_pose: np.ndarray
    """Swing foot (x, y, yaw) [m, m, rad] at the step's start."""
    target: np.ndarray
    """Swing foot (x, y, yaw) at landing."""
    stance_pose: np.ndarray
    zmp_from: np.ndarray | None = None
    """The ZMP reference where the step's weight shift starts (kept once the step started)."""
    lifted: bool = False
    landed: bool = False
    planned_wall_s: float = 0.0
    """Wall time the planning of this step took [s]."""


def min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s * s)


def _rz(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class StepPlanner:
    """Online planner of one robot's steps (module doc).

    Args:
        robot: The robot.
        model: Its model (with the wrist sensors or not: only the kinematics is read).
        duration_s: The run's length [s] (the ZMP reference is laid out for it).
        control_dt_s: The control tick [s] (a whole fraction of ``period_s``).
        timing: Phase durations, the swing height, the crouch.
        period_s: The preview controller's period [s] (its CoM height is the standing CoM's
            less the crouch).
        horizon_s: The preview's length [s].
    """

    def __init__(
        self,
        robot: Robot,
        model: mujoco.MjModel,
        *,
        duration_s: float,
        control_dt_s: float = 1e-3,
        timing: StepTiming | None = None,
        period_s: float = 0.005,
        horizon_s: float = 1.6,
    ) -> None:
        check_positive("duration_s", duration_s)
        ratio = period_s / control_dt_s
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ParameterError(
                f"period_s={period_s} must be a whole multiple of control_dt_s={control_dt_s}"
            )
        self.robot, self.timing = robot, timing or StepTiming()
        self.dt_s, self.period_s, self.sub = control_dt_s, period_s, round(ratio)
        st = robot.standing
        data = mujoco.MjData(model)
        data.qpos[:] = st.qpos
        mujoco.mj_forward(model, data)
        torso = model.body(robot.torso).id
        com = data.subtree_com[torso].copy()
        self.torso_z_m = float(data.xpos[torso, 2])
        self.com_offset_xy = com[:2] - data.xpos[torso, :2]
        self.chains = {s: robot.leg_chain(s) for s in SIDES}
        self.leg_cols = {s: robot.leg_indices(s) for s in SIDES}
        self.feet: dict[str, np.ndarray] = {}
        self.sole_offset: dict[str, np.ndarray] = {}
        self.foot_z_m: dict[str, float] = {}
        for s in SIDES:
            b = model.body(robot.legs[s].foot).id
            r = data.xmat[b].reshape(3, 3) @ self.chains[s].foot_rot.T  # level frame -> world
            yaw = float(np.arctan2(r[1, 0], r[0, 0]))
            self.feet[s] = np.array([data.xpos[b, 0], data.xpos[b, 1], yaw])
            self.foot_z_m[s] = float(data.xpos[b, 2])
            self.sole_offset[s] = (r @ robot.sole(s).centre_m)[:2]
        self.yaw0 = {s: float(self.feet[s][2]) for s in SIDES}
        mid = 0.5 * (self._sole_centre("left") + self._sole_centre("right"))
        self.zmp_offset = com[:2] - mid
        """Standing CoM minus the soles' midpoint: the double-support ZMP target's offset."""
        self.width_m = float(abs(self.feet["left"][1] - self.feet["right"][1]))
        if not 0 <= self.timing.crouch_m < 0.5 * self.torso_z_m:
            raise ParameterError(
                f"crouch_m must be in [0, {0.5 * self.torso_z_m:.3f}) m, got {self.timing.crouch_m}"
            )
        self.preview = PreviewController(
            com_height_m=float(com[2]) - self.timing.crouch_m, period_s=period_s,
            horizon_s=horizon_s,
        )  # fmt: skip
        self.preview.reset(com[:2])
        n_periods = int(np.ceil(duration_s / period_s)) + 2
        self._zmp = np.tile(com[:2], (n_periods + self.preview.n_preview + 1, 1))
        self._n_periods = n_periods
        self.k_period = 0
        self.steps: list[PlannedStep] = []
        self.q_leg = {s: st.joint_q_rad[self.leg_cols[s]].copy() for s in SIDES}
        self.q_upper = st.target_q_rad.copy()
        n = robot.n_joints
        self.q_chunk = np.zeros((self.sub, n))
        self.qd_chunk = np.zeros((self.sub, n))
        self.qdd_chunk = np.zeros((self.sub, n))
        self._q_prev = np.tile(st.joint_q_rad, (2, 1))
        self._first = True
        self.log_com: list[np.ndarray] = []
        self.log_zmp_ref: list[np.ndarray] = []
        self.ik_failures = 0

    # ---------------------------------------------------------------- feet and the ZMP plan
    def _sole_centre(self, side: str, pose: np.ndarray | None = None) -> np.ndarray:
        p = self.feet[side] if pose is None else pose
        off = _rz(p[2] - self.yaw0[side])[:2, :2] @ self.sole_offset[side]
        return p[:2] + off

    def _plan_feet(self, intent: Intent, feet: dict[str, np.ndarray], last_swing: str | None):
        """(swing side, target pose) of ``intent`` from the feet ``feet``."""
        w, length = self.width_m, min(float(intent.length_m), self.timing.max_length_m)
        dx = feet["left"][0] - feet["right"][0]
        other = {"left": "right", "right": "left"}
        alt = other[last_swing] if last_swing else "right"
        lateral = {"left": 1.0, "right": -1.0}
        if intent.step in (StepClass.FORWARD, StepClass.OCHO):
            swing = alt if abs(dx) < 1e-4 else ("right" if dx > 0 else "left")
            stance = feet[other[swing]]
            yaw = intent.side * self.timing.ocho_yaw_rad if intent.step == StepClass.OCHO else 0.0
            target = np.array([stance[0] + length, stance[1] + lateral[swing] * w, yaw])
        elif intent.step == StepClass.BACK:
            swing = alt if abs(dx) < 1e-4 else ("left" if dx > 0 else "right")
            stance = feet[other[swing]]
            target = np.array([stance[0] - length, stance[1] + lateral[swing] * w, 0.0])
        elif intent.step == StepClass.SIDE:
            lead_side = "left" if intent.side > 0 else "right"
            spread = abs(feet["left"][1] - feet["right"][1]) > w + 0.5 * length
            swing = other[lead_side] if spread else lead_side
            stance = feet[other[swing]]
            gap = w if spread else w + length
            target = np.array([stance[0], stance[1] + lateral[swing] * gap, 0.0])
        else:
            raise ParameterError(f"a {intent.step.value} intent is not a step")
        return swing, target

    def add_intent(self, intent: Intent, wall_s: float = 0.0) -> PlannedStep | None:
        """Plan a step for ``intent`` after those planned; None for a pause."""
        if intent.step == StepClass.PAUSE:
            return None
        now = (self.k_period + 1) * self.period_s
        start = now if not self.steps else max(now, self._end(self.steps[-1]))
        feet = self._feet_after(self.steps)
        last = self.steps[-1].swing if self.steps else None
        swing, target = self._plan_feet(intent, feet, last)
        other = "right" if swing == "left" else "left"
        step = PlannedStep(intent=intent, swing=swing, start_s=start,
                           start_pose=feet[swing].copy(), target=target,
                           stance_pose=feet[other].copy(), planned_wall_s=wall_s)  # fmt: skip
        self.steps.append(step)
        self._write_zmp()
        return step

    def refine(self, step: PlannedStep, intent: Intent) -> None:
        """The intent of ``step`` refined (its length known): re-plan it and every later step
        (a step already lifted keeps its target)."""
        i = self.steps.index(step)
        if step.lifted:
            return
        step.intent = intent
        for j in range(i, len(self.steps)):
            s = self.steps[j]
            if s.lifted:
                continue
            feet = self._feet_after(self.steps[:j])
            last = self.steps[j - 1].swing if j > 0 else None
            s.swing, s.target = self._plan_feet(s.intent, feet, last)
            other = "right" if s.swing == "left" else "left"
            s.start_pose, s.stance_pose = feet[s.swing].copy(), feet[other].copy()
        self._write_zmp()

    def _end(self, step: PlannedStep) -> float:
        return step.start_s + self.timing.step_s

    def _feet_after(self, steps) -> dict[str, np.ndarray]:
        feet = {s: p.copy() for s, p in self.feet.items()}
        for st in steps:
            if not st.landed:
                feet[st.swing] = st.target.copy()
        return feet

    def _write_zmp(self) -> None:
        """The ZMP reference from the first unfinished step on (module doc)."""
        tm = self.timing
        k_now = self.k_period
        todo = [s for s in self.steps if self._end(s) > k_now * self.period_s]
        if not todo:
            return
        k0 = max(k_now + 1, round(todo[0].start_s / self.period_s))
        z, n, T = self._zmp, self._zmp.shape[0], self.period_s
        prev = z[k0 - 1].copy()
        done = k0  # written up to here
        for st in todo:
            if st.zmp_from is not None and st.start_s < k0 * T:
                prev = st.zmp_from  # running: its shift goes on from where it started
            st.zmp_from = prev.copy()
            stance_side = "right" if st.swing == "left" else "left"
            stance = self._sole_centre(stance_side, st.stance_pose)
            landed = 0.5 * (stance + self._sole_centre(st.swing, st.target)) + self.zmp_offset
            if tm.zmp_inset_m > 0:  # towards the swing sole (still inside the stance sole)
                towards = self._sole_centre(st.swing, st.start_pose) - stance
                stance = stance + tm.zmp_inset_m * towards / max(np.linalg.norm(towards), 1e-9)
            i0 = max(k0, int(np.ceil(st.start_s / T - 1e-9)))
            i1 = min(n, int(np.ceil(self._end(st) / T - 1e-9)))
            z[done:i0] = prev  # standing between the steps
            t = np.arange(i0, i1) * T
            a = min_jerk((t - st.start_s) / tm.shift_s)
            b = min_jerk((t - st.start_s - tm.shift_s - tm.swing_s) / tm.settle_s)
            z[i0:i1] = prev + np.outer(a, stance - prev) + np.outer(b, landed - stance)
            prev, done = landed, max(done, i1)
        z[done:] = prev

    # ---------------------------------------------------------------- one period
    def advance(self) -> None:
        """Plan the next period: the CoM, the feet and the joint references of its ticks
        (``q_chunk``, ``qd_chunk``, ``qdd_chunk``, one row per control tick)."""
        k, pc = self.k_period, self.preview
        n = pc.n_preview
        if k + n + 1 > self._zmp.shape[0]:
            raise ParameterError("the planner ran past its duration_s")
        state0 = pc.state.copy()
        self.log_zmp_ref.append(self._zmp[k].copy())
        jerk = pc.step(self._zmp[k : k + n + 1])
        taus = np.arange(self.sub) * self.dt_s
        com = pc.com_between(state0, jerk, taus)[:, 0, :]
        self.log_com.append(com[0].copy())
        t_ticks = k * self.period_s + taus
        tm = self.timing
        z = self.torso_z_m - tm.crouch_m * min_jerk(t_ticks / tm.crouch_s)
        torso = np.column_stack([com - self.com_offset_xy, z])
        for s in SIDES:
            pos, yaw = self._foot_path(s, t_ticks)
            target = pos - torso  # torso upright: the torso frame is the world's, shifted
            c, sn = np.cos(yaw), np.sin(yaw)
            rz = np.zeros((yaw.size, 3, 3))
            rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1] = c, -sn, sn, c
            rz[:, 2, 2] = 1.0
            rot = rz @ self.chains[s].foot_rot
            if self.robot.analytic_leg is not None:  # DARWIN: the closed form (docs/gait.md)
                q_leg, ok = solve_leg_ik(target, rot, s, geometry=self.robot.analytic_leg)
            else:
                q_leg, ok = self.chains[s].solve(target, rot, q_init_rad=self.q_leg[s])
            self.ik_failures += int(np.count_nonzero(~ok))
            self.q_chunk[:, self.leg_cols[s]] = q_leg
            self.q_leg[s] = q_leg[-1].copy()
        upper = np.ones(self.robot.n_joints, dtype=bool)
        for s in SIDES:
            upper[self.leg_cols[s]] = False
        self.q_chunk[:, upper] = self.q_upper[upper]
        prev = self._q_prev
        if self._first:
            prev[:] = self.q_chunk[0]
            self._first = False
        full = np.concatenate([prev, self.q_chunk])
        qd = np.diff(full, axis=0) / self.dt_s
        self.qd_chunk[:] = qd[1:]
        self.qdd_chunk[:] = np.diff(qd, axis=0) / self.dt_s
        prev[:] = self.q_chunk[-2:]
        self.k_period += 1

    def _foot_path(self, side: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions (m, 3) of the ``side`` foot body and its yaw (m,) at times ``t``."""
        tm = self.timing
        pose = np.tile(self.feet[side], (t.size, 1))
        z = np.full(t.size, self.foot_z_m[side])
        for st in self.steps:
            if st.swing != side:
                continue
            t_lift = st.start_s + tm.shift_s
            if t[0] >= t_lift + tm.swing_s:
                if not st.landed:  # landed: the foot's new place
                    st.landed = st.lifted = True
                    self.feet[side] = st.target.copy()
                    pose[:] = st.target
                continue
            if t[-1] < t_lift:
                break
            st.lifted = True
            s = (t - t_lift) / tm.swing_s
            a = min_jerk(s)[:, None]
            pose = st.start_pose + a * (st.target - st.start_pose)
            z = z + tm.swing_height_m * self._lift(s)
            break
        return np.column_stack([pose[:, :2], z]), pose[:, 2]

    def _lift(self, s: np.ndarray) -> np.ndarray:
        """The swing foot's height over ``swing_height_m`` at swing phase ``s`` in [0, 1]."""
        tm = self.timing
        sc = np.clip(s, 0.0, 1.0)
        if tm.rise_s is None:
            return 64.0 * sc**3 * (1.0 - sc) ** 3
        r = tm.rise_s / tm.swing_s
        return min_jerk(sc / r) * min_jerk((1.0 - sc) / r)

    @property
    def support_now(self) -> str:
        """'double', or the stance side while a foot swings."""
        return self.support_at(self.k_period * self.period_s)

    def support_at(self, t: float) -> str:
        """The planned support at time ``t`` [s]: 'double', or the stance side of a swing."""
        tm = self.timing
        for st in self.steps:
            t_lift = st.start_s + tm.shift_s
            if t_lift <= t < t_lift + tm.swing_s:
                return "right" if st.swing == "left" else "left"
        return "double"
