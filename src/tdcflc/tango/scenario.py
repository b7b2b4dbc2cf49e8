"""A led dance: the leader's forces at the hands, the follower's steps, a joint controller.

:func:`run_tango` builds the robot's model with wrist sensors, the standing start, the
model-derived M-bar of every joint (``derive_mbar``, margin 0.5, at the standing pose), a
registered controller on all the joints (TDC-FLC by default), and steps a
:class:`tdcflc.sim.ClosedLoop` tick by tick. Each tick: the leader's wrench goes into
``xfrc_applied`` of the hand bodies (the loop never writes it); the wrist sensors are read
(the state after the previous tick's physics), the admittance layer updates, a new intent is
planned (:class:`tdcflc.tango.planner.StepPlanner`) or a refined one re-planned; every 5 ms the
planner lays out the next ticks' joint references, which the controller tracks
(:class:`PlannedReference`: the loop's own reference is the standing pose, held only for
its fall check). The measures are those of :mod:`tdcflc.tango.measures`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from tdcflc.control.registry import controller_names, make_controller
from tdcflc.errors import check_choice, check_positive
from tdcflc.metrics import joint_metrics
from tdcflc.robot.description import Robot
from tdcflc.robot.support import SUPPORT_CODES
from tdcflc.sim.loop import ClosedLoop
from tdcflc.sim.mbar import derive_mbar
from tdcflc.sim.options import ControlGroup, SimOptions
from tdcflc.sim.reference import Reference
from tdcflc.tango.follower import AdmittanceFollower, FollowerParams
from tdcflc.tango.leader import LeaderParams, LeadSchedule, generate_leads
from tdcflc.tango.measures import (
    MATCH_WINDOW_S,
    accuracy,
    force_rms,
    lags,
    led_health,
    lift_offs,
    match_leads,
)
from tdcflc.tango.planner import StepPlanner, StepTiming
from tdcflc.tango.sensing import SIDES, WristSensing, hand_bodies, model_with_wrist_sensors

CALIBRATE_S = 0.5
"""The wrist sensors' baseline is taken at this time [s] (before the leader's first lead)."""


class PlannedReference:
    """``inner`` tracking the planner's reference of the present tick (``q_ref``, ``qd_ref``,
    ``qdd_ref``, filled before each tick) instead of the loop's."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.n = inner.n
        self.q_ref = np.zeros(self.n)
        self.qd_ref = np.zeros(self.n)
        self.qdd_ref = np.zeros(self.n)

    @property
    def s(self):
        return self.inner.s

    @property
    def last_correction(self):
        return self.inner.last_correction

    def reset(self, q, qd, tau=None) -> None:
        self.inner.reset(q, qd, tau)

    def reset_s(self) -> None:
        self.inner.reset_s()

    def torque(self, q, qd, q_ref, qd_ref, qdd_ref, tau_applied=None):
        return self.inner.torque(q, qd, self.q_ref, self.qd_ref, self.qdd_ref, tau_applied)


@dataclass(frozen=True, kw_only=True)
class TangoConfig:
    """One led run (docs/tango.md)."""

    duration_s: float = 10.0
    controller: str = "tdc-flc"
    leader: LeaderParams = field(default_factory=LeaderParams)
    follower: FollowerParams = field(default_factory=FollowerParams)
    timing: StepTiming = field(default_factory=StepTiming)
    sensor_noise_n: float = 0.02
    kp: float = 100.0
    kd: float = 20.0
    leak_hz: float = 0.5
    mbar_margin: float = 0.5

    def __post_init__(self) -> None:
        check_positive("duration_s", self.duration_s)
        check_choice("controller", self.controller, controller_names())


@dataclass(kw_only=True)
class TangoResult:
    """What a led run measured, and its logs."""

    config: TangoConfig
    seed: int
    leads: tuple
    intents: list
    outcomes: list
    """The judged leads (those whose window ended before the run did) and how each was read."""
    t_s: np.ndarray
    lead_wrench: np.ndarray
    """(T, 2, 6) the leader's wrench at the hands (world)."""
    read_lead: np.ndarray
    """(T, 3) the lead as the admittance layer read it: net force x, y, the couple [N]."""
    sole_height_m: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray
    feet_xy: np.ndarray
    """(T, 2, 2) the foot bodies' positions (left, right) [m]."""
    joint_names: tuple[str, ...]
    tau_nm: np.ndarray
    """(T, n) the torque the actuators applied [N m]."""
    foot_force_n: np.ndarray
    """(T, 2) the feet's normal forces (left, right) [N]."""
    support: np.ndarray
    """(T,) the planned support (``SUPPORT_CODES``)."""
    weight_n: float
    mbar: np.ndarray
    """(n,) the controller's M-bar [kg m^2]."""
    fell: dict | None
    lag_s: np.ndarray
    planning_wall_s: list
    wall_s: float

    @property
    def accuracy(self) -> float:
        return accuracy(self.outcomes)

    def summary(self) -> dict:
        """The run's numbers as plain JSON values."""
        err = self.q - self.q_ref
        rms = np.sqrt(np.mean(err**2, axis=0)) if err.size else np.zeros(0)
        lag = self.lag_s[np.isfinite(self.lag_s)]
        n_steps = sum(1 for o in self.outcomes if o.lead.step.value != "pause")
        return {
            "seed": self.seed,
            "controller": self.config.controller,
            "force_gain": self.config.leader.force_gain,
            "duration_s": float(self.t_s[-1] + (self.t_s[1] - self.t_s[0]))
            if self.t_s.size > 1
            else 0.0,
            "leads": len(self.leads),
            "leads_judged": len(self.outcomes),
            "step_leads": n_steps,
            "intent_accuracy": self.accuracy,
            "wrong": [
                f"{o.lead.onset_s:.2f} s {o.lead.step.value}: {o.why}"
                for o in self.outcomes
                if not o.right
            ],
            "lag_median_s": float(np.median(lag)) if lag.size else float("nan"),
            "lag_s": [round(float(x), 4) for x in self.lag_s],
            "steps_taken": int(sum(x.size for x in lift_offs(self.t_s, self.sole_height_m))),
            "interaction_force_rms_n": force_rms(self.lead_wrench[:, :, 0:3]),
            "largest_lead_n": max((ld.force_n for ld in self.leads), default=0.0),
            "fell": self.fell,
            "joint_rms_rad": {j: float(r) for j, r in zip(self.joint_names, rms, strict=True)},
            "joint_rms_max_rad": float(rms.max()) if rms.size else float("nan"),
            "joints": self.joint_metrics(),
            "health": self.health(),
            "planning_wall_max_s": max(self.planning_wall_s, default=0.0),
            "step_time_s": self.config.timing.step_s,
            "wall_s": self.wall_s,
        }

    def joint_metrics(self) -> dict[str, dict[str, float]]:
        """Per joint: the study's metrics (:func:`tdcflc.metrics.joint_metrics`) of the
        planned reference minus the angle and of the applied torque."""
        err = self.q - self.q_ref
        return {
            j: joint_metrics(err[:, i], self.tau_nm[:, i]) for i, j in enumerate(self.joint_names)
        }

    def health(self) -> dict:
        """The plant's health (:func:`tdcflc.tango.measures.led_health`)."""
        return led_health(self.support, self.foot_force_n, self.sole_height_m,
                          weight_n=self.weight_n,
                          planned_height_m=self.config.timing.swing_height_m)  # fmt: skip


def _mbar(model, robot: Robot, margin: float) -> np.ndarray:
    qpos = robot.standing.qpos[None, :]
    mbar, _, _ = derive_mbar(model, qpos, np.zeros((1, model.nv)), robot.joint_names,
                             margin=margin)  # fmt: skip
    return mbar


def _sole_heights_into(data, foot_ids, chains, corners, out) -> None:
    for i in range(2):
        b = foot_ids[i]
        r = data.xmat[b].reshape(3, 3) @ chains[i].foot_rot.T
        out[i] = float((data.xpos[b] + corners[i] @ r.T)[:, 2].min())


def run_tango(robot: Robot, config: TangoConfig | None = None, *, seed: int) -> TangoResult:
    """Run one led dance of ``config.duration_s`` with the leader of ``seed`` (its sensor
    noise from ``[seed, 2]``)."""
    config = config or TangoConfig()
    model = model_with_wrist_sensors(robot)
    dt = 1e-3
    n_ticks = round(config.duration_s / dt)
    hands = hand_bodies(robot)
    hand_ids = np.array([model.body(hands[s]).id for s in SIDES])
    st = robot.standing
    n = robot.n_joints
    ref = Reference(t_s=np.array([0.0, config.duration_s + dt]), joint_names=robot.joint_names,
                    q=np.tile(st.target_q_rad, (2, 1)), qd=np.zeros((2, n)),
                    qdd=np.zeros((2, n)))  # fmt: skip
    mbar = _mbar(model, robot, config.mbar_margin)
    inner = make_controller(
        config.controller, n, mbar=mbar, dt_s=dt,
        kp=config.kp, kd=config.kd, torque_limit_nm=robot.torque_limits_nm[:, 1],
        leak_hz=config.leak_hz,
    )  # fmt: skip
    ctl = PlannedReference(inner)
    options = SimOptions.for_robot(robot, duration_s=n_ticks * dt)
    loop = ClosedLoop(model, ref, [ControlGroup(joints=robot.joint_names, controller=ctl)],
                      rng=np.random.default_rng([seed, 3]), options=options,
                      initial_qpos=st.qpos, initial_qvel=np.zeros(model.nv))  # fmt: skip
    model, data = loop.model, loop.data
    leads = generate_leads(config.duration_s, rng=np.random.default_rng(seed),
                           weight_n=robot.weight_n, params=config.leader)  # fmt: skip
    mujoco.mj_forward(model, data)
    half = 0.5 * float(np.linalg.norm(data.xpos[hand_ids[0]] - data.xpos[hand_ids[1]]))
    sched = LeadSchedule(leads, hand_offset_m=half)
    sensing = WristSensing(model, rng=np.random.default_rng([seed, 2]),
                           noise_n=config.sensor_noise_n, dt_s=dt)  # fmt: skip
    follower = AdmittanceFollower(config.follower, dt_s=dt)
    planner = StepPlanner(robot, model, duration_s=config.duration_s, control_dt_s=dt,
                          timing=config.timing)  # fmt: skip
    chains = [robot.leg_chain(s) for s in SIDES]
    corners = [robot.sole(s).corners_m() for s in SIDES]
    foot_ids = [model.body(robot.legs[s].foot).id for s in SIDES]

    W = np.zeros((n_ticks, 2, 6))
    read = np.zeros((n_ticks, 3))
    soles = np.zeros((n_ticks, 2))
    q_ref = np.zeros((n_ticks, n))
    feet = np.zeros((n_ticks, 2, 2))
    support = np.zeros(n_ticks, dtype=np.int8)
    current = None
    plan_wall = []
    t_wall = time.perf_counter()
    k_done = 0
    for k in range(n_ticks):
        t = k * dt
        i = k % planner.sub
        if i == 0:
            planner.advance()
        ctl.q_ref[:] = planner.q_chunk[i]
        ctl.qd_ref[:] = planner.qd_chunk[i]
        ctl.qdd_ref[:] = planner.qdd_chunk[i]
        q_ref[k] = ctl.q_ref
        support[k] = SUPPORT_CODES[planner.support_at(t)]
        sched.wrench_into(t, W[k])
        data.xfrc_applied[hand_ids] = W[k]
        if abs(t - CALIBRATE_S) < 0.5 * dt:
            sensing.calibrate(data)
        if t >= CALIBRATE_S:
            est = sensing.update(data)
            intent = follower.update(t, est, data.xpos[hand_ids])
            read[k] = follower.read
            if intent is not None:
                t0 = time.perf_counter()
                if not intent.final:
                    current = planner.add_intent(intent)
                elif current is not None:
                    planner.refine(current, intent)
                plan_wall.append(time.perf_counter() - t0)
        _sole_heights_into(data, foot_ids, chains, corners, soles[k])
        feet[k] = data.xpos[foot_ids, 0:2]
        k_done = k + 1
        if not loop.step():
            break
    wall = time.perf_counter() - t_wall
    res = loop.result()
    m = min(k_done, res.q.shape[0])
    t_s = np.arange(m) * dt
    # the leads judged: those whose window ended before the run did (a fall ends it)
    judged = tuple(ld for ld in leads if ld.onset_s + ld.duration_s + MATCH_WINDOW_S <= m * dt)
    outcomes = match_leads(judged, follower.log)
    lifts = lift_offs(t_s, soles[:m])
    fell = None
    if res.failure is not None:
        f = res.failure
        fell = {"time_s": f.time_s, "kind": f.kind, "reason": f.reason, "joint": f.joint,
                "support": planner.support_now}  # fmt: skip
    return TangoResult(
        config=config, seed=int(seed), leads=leads, intents=list(follower.log),
        outcomes=outcomes, t_s=t_s, lead_wrench=W[:m], read_lead=read[:m],
        sole_height_m=soles[:m], q=np.asarray(res.q[:m]), q_ref=q_ref[:m], feet_xy=feet[:m],
        joint_names=robot.joint_names, tau_nm=np.asarray(res.tau_applied[:m]),
        foot_force_n=np.asarray(res.foot_force_n[:m]), support=support[:m],
        weight_n=float(robot.weight_n), mbar=np.asarray(mbar, dtype=float), fell=fell,
        lag_s=lags(outcomes, lifts),
        planning_wall_s=plan_wall, wall_s=wall,
    )  # fmt: skip
