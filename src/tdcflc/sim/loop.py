"""The closed loop: MuJoCo, controllers on joint groups, a reference, joint disturbances.

:class:`ClosedLoop` is built once per run and advanced tick by tick (:meth:`ClosedLoop.step`) or
to the end (:meth:`ClosedLoop.run`); :func:`simulate` is build + run + result. One control tick
k (sample period ``L = control_dt_s``, default 1 ms) is four stages:

1. *sense* (after the previous tick's physics): q, qd of every joint under control and the
   torque the actuators *applied* during tick k - 1 (``actuator_force * gear``, after MuJoCo's
   clamping: the TDE must see it, docs/references.md "applied torque") are in the state buffer;
2. *control*: each group's controller computes its torque command from the reference (a
   controller that refuses the tick with :class:`~tdcflc.errors.NonFiniteError`, a NaN state
   or an overflowing torque, ends the run as diverged, "non-finite state or torque", at that
   joint);
3. *actuate*: the explicit disturbances (viscous, noise, an explicit Coulomb torque) go into
   ``data.qfrc_applied``, the commands (plus a group's feed-forward torque) into ``data.ctrl``;
   the tick is logged into preallocated arrays and checked for a fall or a divergence;
4. *physics*: ``mj_step`` advances ``control_dt_s / model.opt.timestep`` steps (a whole number).
   Dry friction that sticks (``coulomb_model="frictionloss"``) is MuJoCo's friction constraint,
   set on the run's own copy of the model and solved inside the step; its torque is logged as
   the tick's Coulomb component.

Two paths run these stages, with the same arithmetic and the same results to the bit. The
compiled tick (:mod:`tdcflc.sim.tick`, :func:`tdcflc.sim.tick_kernel.tick`) does stages 1-3 of
every group in one compiled call per tick, on zero-copy views of ``mjData``'s arrays and of the
controllers' own state; Python then only calls ``mj_step`` and checks the time. It runs when
every group's controller is one the kernel knows (TDC with no, the linear, the terminal-sliding,
the fuzzy or the piecewise-linear correction, the benchmark's TDC variants, PD, the servo).
Any other controller (a correction registered from outside, a
:class:`~tdcflc.sim.hardware.HardwareInterface`, computed torque) runs on the general
path, which calls each controller's ``torque()`` from Python and the per-joint work of stages 1
and 3 in two compiled kernels (:mod:`tdcflc.sim.kernels`): a few microseconds more per tick.
``ClosedLoop.compiled`` says which. Nothing is allocated per tick on either path. With
``SimOptions(log="summary")`` the compiled path keeps a window of rows instead of the whole
logs and counts the metrics and the plant health as it goes (:mod:`tdcflc.sim.summary`,
:mod:`tdcflc.sim.online`; :meth:`ClosedLoop.watch_health`). Contact forces
and the centre of pressure are computed every ``contact_log_every`` ticks (NaN in between); the
compiled tick also logs the sole heights and the CoP's support margin from MuJoCo's kinematics
inside each step (the general path leaves them to :mod:`tdcflc.sim.health` and
:mod:`tdcflc.sim.balance`, which compute the same numbers from the logged poses). The
servo-hardware model (:mod:`tdcflc.sim.hardware`: encoder counts, latency, a control period of
several physics ticks, a current loop, a position-only servo) acts between stages 1 and 2 from
inside a group's controller (:class:`~tdcflc.sim.hardware.HardwareInterface`), so this loop has
no hook for it.

The run's set-up steps before its buffers (validation, the noise draw, the plant's copy, the
initial state) are functions of :mod:`tdcflc.sim.loop_setup`. The module is still longer than the
project's 400-line mark because what is left is one object: the buffers it lays out
(``ClosedLoop._buffers``) are what both hot paths (:meth:`ClosedLoop.advance` and the compiled
ticks) bind to locals once per call and what :meth:`ClosedLoop.result` returns views of; split,
one run's state would be spread over modules that each depend on the other's buffer layout.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from tdcflc.errors import NonFiniteError, ParameterError
from tdcflc.robot.feet import sole_boxes
from tdcflc.sim.contact import ContactProbe
from tdcflc.sim.detect import REASONS, Failure, Status
from tdcflc.sim.disturbances import JointDisturbance
from tdcflc.sim.kernels import MAX_SOLE_GEOMS, feet_into, friction_into, post_step, pre_step
from tdcflc.sim.lookup import base_body
from tdcflc.sim.loop_setup import draw_noise, initial_state, plant_copy, validate
from tdcflc.sim.online import WINDOW_TICKS, HealthWatch, OnlineHealth
from tdcflc.sim.options import ControlGroup, SimOptions
from tdcflc.sim.reference import Reference
from tdcflc.sim.result import SimResult
from tdcflc.sim.summary import accumulate, new_sums, servo_rms, summary_metrics
from tdcflc.sim.tick import TickTables, compiled_plan
from tdcflc.sim.tick_kernel import CODE_FIS, CODE_FRICTION_LAYOUT, CONTROL, SENSE, tick


def _feet(model, options, n_sub) -> tuple[np.ndarray, np.ndarray]:
    """Each foot's sole geom ids (2, MAX_SOLE_GEOMS; -1 padded, all -1: not logged) of
    ``options.foot_geoms`` and their boxes (:func:`tdcflc.robot.feet.sole_boxes`): logged after
    each step from MuJoCo's kinematics of the state the step started from, which is the tick's
    logged pose only with one physics step per tick and a one-stage integrator (not RK4)."""
    feet = np.full((2, MAX_SOLE_GEOMS), -1, dtype=np.int64)
    box = np.zeros((2 * MAX_SOLE_GEOMS, 6))
    one_stage = n_sub == 1 and model.opt.integrator != mujoco.mjtIntegrator.mjINT_RK4
    if options.foot_geoms is None or not one_stage:
        return feet, box
    if max(len(g) for g in options.foot_geoms) > MAX_SOLE_GEOMS:
        return feet, box
    names = [g for side in options.foot_geoms for g in side]
    if min(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in names) < 0:
        return feet, box
    for f, side in enumerate(options.foot_geoms):
        ids, boxes = sole_boxes(model, side)
        feet[f, : ids.size] = ids
        box[f * MAX_SOLE_GEOMS : f * MAX_SOLE_GEOMS + ids.size] = boxes
    return feet, box


class ClosedLoop:
    """One closed-loop run, set up once and advanced tick by tick.

    The constructor validates everything (joints, actuators, reference columns, durations,
    initial state) before any work, draws the whole run's noise from ``rng``, puts the model in
    its initial state (``initial_qpos``, default ``model.qpos0`` with the controlled joints at
    the reference's first sample; ``initial_qvel``, default the reference's first velocity) and
    resets the controllers. :meth:`step` then runs one tick, :meth:`run` all that are left;
    :meth:`result` returns what was logged so far. A fall or divergence ends the run; ``status``
    and ``failure`` say so. ``model`` and ``data`` are MuJoCo's objects of this run (a viewer
    may draw ``data`` and apply perturbations to it between ticks: the loop writes
    ``qfrc_applied`` and ``ctrl`` every tick but never ``xfrc_applied``, so a force put there
    acts until it is changed); ``model`` is a copy of the one given when a disturbance's
    friction is the friction constraint. ``data`` may be given: an ``MjData`` of ``model`` to
    run in (a viewer stays bound to the one it was opened with, so a restart builds a new loop
    in it); it is reset (``mj_resetData``) first, and the run is then the same, to the bit, as
    in a new one.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        reference: Reference,
        groups: Sequence[ControlGroup],
        *,
        rng: np.random.Generator,
        disturbances: Mapping[str, JointDisturbance] | None = None,
        options: SimOptions | None = None,
        initial_qpos: np.ndarray | None = None,
        initial_qvel: np.ndarray | None = None,
        data: mujoco.MjData | None = None,
    ) -> None:
        options = options or SimOptions()
        disturbances = dict(disturbances or {})
        plan = validate(
            model, reference, groups, disturbances, options, initial_qpos, initial_qvel, data
        )
        table = draw_noise(plan, disturbances, rng)
        model, ff = plant_copy(model, plan, reference, groups, disturbances)
        data = initial_state(model, plan, data, initial_qpos, initial_qvel)
        self._buffers(model, data, options, plan, table)
        self.model, self.data = model, data
        self.options = options
        self.joint_names = tuple(plan.names)
        self.dt_s = plan.dt_s
        self.n_substeps = plan.n_sub
        self.n_ticks = plan.n_steps
        """Ticks planned (the whole reference, or ``options.duration_s``)."""
        self.tick = 0
        """Ticks done; the next :meth:`step` runs tick ``tick``."""
        self.status = Status.OK
        self.failure: Failure | None = None
        self.wall_time_s = 0.0
        """Wall time spent in the ticks [s] (set-up excluded)."""
        self._post(0)
        self._controllers(groups, plan.slices, ff)
        self._tables = self._compile(groups)
        """The compiled tick's tables (:mod:`tdcflc.sim.tick`), or None: the general path."""
        if self._window and self._tables is None:  # the general path keeps the whole logs
            self._logs(plan.n_steps, 0)
            self._post(0)
            self._controllers(groups, plan.slices, ff)
        self._online: OnlineHealth | None = None

    def _buffers(self, model, data, options, plan, table) -> None:
        """The run's buffers and logs, allocated once (the ticks only index them)."""
        names, qadr, dadr, aid, gear = plan.names, plan.qadr, plan.dadr, plan.aid, plan.gear
        n_steps, n_sub, dt = plan.n_steps, plan.n_sub, plan.dt_s
        qr, qdr, qddr, support = plan.qr, plan.qdr, plan.qddr, plan.support
        fcols = np.flatnonzero(table.frictionloss_nm > 0).astype(np.int64)
        self._fcol, self._fdof = fcols, dadr[fcols].astype(np.int64)
        base = base_body(model)
        crit = options.criteria
        min_z = crit.min_height_fraction * float(data.xpos[base, 2]) if base >= 0 else -np.inf
        probe = ContactProbe(model, options)

        # ---- buffers (allocated once; the ticks only index them)
        n = len(names)
        self._st = np.zeros((4, n))
        self._idx = np.stack([qadr, dadr, aid]).astype(np.int64)
        self._par = np.stack(
            [gear, table.coulomb_nm, table.smoothing_rad_s, table.viscous_nm_s_rad]
        )
        self._noise = table.noise
        self._fault = np.zeros(1, dtype=np.int64)
        self._nq = model.nq
        self._crit = np.array(
            [min_z, crit.min_cos_tilt, crit.max_abs_error_rad, crit.max_abs_velocity_rad_s, base]
        )
        self._feet, self._feet_box = _feet(model, options, n_sub)
        # the summary log keeps a window of rows when the compiled tick runs and logs the feet
        # (else the whole logs, from which the same sums and counts are taken)
        window = 0
        if options.log == "summary" and self._feet[0, 0] >= 0 and probe.sensor_adr is not None:
            window = WINDOW_TICKS * int(options.contact_log_every)
        if window >= n_steps:
            window = 0
        self._logs(n_steps, window)
        self._lay = np.zeros((0, 4), dtype=np.int64)
        if probe.enabled and probe.sensor_adr is not None:
            self._lay = np.array(probe.sensor_adr, dtype=np.int64)
        self._probe = probe
        self._slow_probe = probe.enabled and probe.sensor_adr is None
        self._qr, self._qdr, self._qddr, self._support = qr, qdr, qddr, support
        self._change = np.zeros(n_steps, dtype=bool)
        self._change[1:] = support[1:] != support[:-1]
        self._t_min = data.time + (np.arange(n_steps) + 0.5) * dt  # past this after tick k
        self._t_min_list = self._t_min.tolist()
        self._sums = new_sums(n) if options.log == "summary" else None
        self._n_summed = 0  # ticks added to the summary log's sums

    def _logs(self, n_steps: int, window: int) -> None:
        """The logs: every tick's (``window`` 0), or a window of ``window`` + 1 rows (the
        summary log; row ``window`` takes the contacts sensed after the window's last tick)."""
        rows = window + 1 if window else n_steps
        n = self._st.shape[1]
        self._window, self._base = window, 0
        self._L = np.zeros((6, rows, n))
        self._log_s = np.zeros((rows, n))
        self._log_corr = np.zeros((rows, n))
        self._log_qpos = np.zeros((rows, self._nq))
        self._C = np.full((rows, 5), np.nan)
        self._C[:, 4] = 0.0
        self._H = np.full((rows, 2), np.nan)  # sole heights, from the steps' kinematics
        self._M = np.full(rows, np.nan)  # the CoP's margin in the loaded soles' polygon

    def watch_health(self, watch: HealthWatch) -> None:
        """Count the plant health of ``watch`` as the run goes (the summary log,
        :mod:`tdcflc.sim.online`; before the first tick): :meth:`health` and :meth:`cop` then
        give the figures of :func:`tdcflc.sim.health.plant_health` and
        :func:`tdcflc.sim.balance.cop_support_margin` without the logs."""
        if self._sums is None:
            raise ParameterError(
                "watch_health needs the summary log: SimOptions(log='summary'), got "
                f"log={self.options.log!r}"
            )
        if self.tick:
            raise ParameterError(f"watch_health must come before the first tick (tick {self.tick})")
        missing = [j for j in watch.test_joints if j not in self.joint_names]
        if missing:
            raise ParameterError(
                f"watch_health: joints {missing} are not under control; valid: "
                f"{', '.join(self.joint_names)}"
            )
        self._online = OnlineHealth(watch, self.joint_names, self._support)

    def health(self, result: SimResult) -> dict:
        """The plant-health figures counted so far (:meth:`watch_health`), for ``result``
        (this loop's :meth:`result`)."""
        if self._online is None:
            raise ParameterError("health() needs watch_health(...) before the run")
        w = self._online.watch
        if result.logged:  # the whole logs were kept (general path, or a short run)
            from tdcflc.sim.health import plant_health

            return plant_health(result, test_joints=w.test_joints, sole_heights=w.sole_heights,
                                planned_heights_m=w.planned_heights_m, friction_nm=w.friction_nm,
                                targets=w.targets)  # fmt: skip
        test = set(w.test_joints)
        servo = [i for i, j in enumerate(self.joint_names) if j not in test]
        return self._online.figures(result, servo_rms(self._sums, self._n_summed, servo))

    def cop(self) -> dict | None:
        """The CoP check counted so far (:meth:`watch_health`; the dict of
        :func:`tdcflc.sim.balance.cop_support_margin`); None when the whole logs were kept
        (the check then reads them)."""
        if self._online is None:
            raise ParameterError("cop() needs watch_health(...) before the run")
        return None if not self._window else self._online.cop()

    def _count(self, upto: int) -> None:
        """Add the final rows up to tick ``upto`` (global) to the summary's sums and counts."""
        if self._sums is None or upto <= self._n_summed:
            return
        b = self._base
        r0, r1 = self._n_summed - b, upto - b
        accumulate(r0, r1, self._n_summed, self._qr, self._L, self._sums)
        if self._online is not None and self._window:
            self._online.add(r0, r1, self._n_summed, self._L, self._C, self._H, self._M,
                             self._log_qpos, self.options.foot_geoms)  # fmt: skip
        self._n_summed = upto

    def _next_window(self) -> None:
        """The window is full (its last tick sensed): count it and start the next one, whose
        first row takes the contacts sensed after the last tick."""
        W = self._window
        self._count(self._base + W)
        self._base += W
        C, H, M = self._C, self._H, self._M
        C[0] = C[W]
        C[1:] = np.nan
        C[1:, 4] = 0.0
        H[:] = np.nan
        M[:] = np.nan
        self._tables.shift(self._base)

    def _controllers(self, groups, slices, ff) -> None:
        """Each controller reset at the initial state, and each group's views for the ticks."""
        st, qr, qdr, qddr = self._st, self._qr, self._qdr, self._qddr
        q, qd, tau_app = st[0], st[1], st[3]
        self._groups = []
        for g, sl, ffg in zip(groups, slices, ff, strict=True):
            g.controller.reset(q[sl].copy(), qd[sl].copy(), None)
            self._groups.append(
                (
                    g.controller,
                    sl,
                    q[sl],
                    qd[sl],
                    tau_app[sl],
                    qr[:, sl],
                    qdr[:, sl],
                    qddr[:, sl],
                    self._log_s[:, sl],
                    self._log_corr[:, sl],
                    g.reset_on_support_change,
                    ffg,
                )
            )

    def _compile(self, groups) -> TickTables | None:
        """The compiled tick's tables when every group's controller is one the kernel knows
        and the run's friction rows were found; None: the general path."""
        if self._slow_probe or not compiled_plan(g.controller for g in groups):
            return None
        tables = TickTables(self, [(r[0], r[1], r[11], r[10]) for r in self._groups])
        return tables if tables.ok else None

    def _post(self, k: int) -> None:
        d = self.data
        post_step(
            k, d.qpos, d.qvel, d.actuator_force, d.sensordata, self._idx, self._par, self._st,
            self._L, self._lay, self._C, float(self.options.contact_threshold_n),
            int(self.options.contact_log_every),
        )  # fmt: skip

    @property
    def done(self) -> bool:
        """True when the run has ended (every tick done, or a fall or divergence)."""
        return self.failure is not None or self.tick >= self.n_ticks

    @property
    def time_s(self) -> float:
        """Simulated time of the next tick [s] (``tick * dt_s``)."""
        return self.tick * self.dt_s

    def step(self) -> bool:
        """Run one control tick; True while the run goes on (False once it has ended)."""
        return self.advance(1)

    def run(self) -> SimResult:
        """Run every tick left and return the result."""
        self.advance(None)
        return self.result()

    @property
    def compiled(self) -> bool:
        """True when the ticks run as one compiled call each (every group's controller is one
        the kernel knows, :mod:`tdcflc.sim.tick`); False: the general path, which calls each
        controller's ``torque()`` from Python (any :class:`~tdcflc.control.Controller`)."""
        return self._tables is not None

    def advance(self, n_ticks: int | None) -> bool:
        """Run up to ``n_ticks`` ticks (None: all that are left); True while the run goes on."""
        going = self._advance(n_ticks)
        self._count(self.tick)  # the rows now final
        return going

    def _advance(self, n_ticks: int | None) -> bool:
        if self.done:
            return False
        k0 = self.tick
        k_end = self.n_ticks if n_ticks is None else min(self.n_ticks, k0 + int(n_ticks))
        if self._tables is not None:
            return self._advance_compiled(k0, k_end)
        model, data, st, idx, par = self.model, self.data, self._st, self._idx, self._par
        tau, qr, noise, L, log_qpos = st[2], self._qr, self._noise, self._L, self._log_qpos
        C, lay, crit, fault = self._C, self._lay, self._crit, self._fault
        qpos, qvel, act_force, sdata = data.qpos, data.qvel, data.actuator_force, data.sensordata
        ctrl, qfrc, xpos, xmat = data.ctrl, data.qfrc_applied, data.xpos, data.xmat
        slow_probe, probe, rt, change = self._slow_probe, self._probe, self._groups, self._change
        every = int(self.options.contact_log_every)
        thr = float(self.options.contact_threshold_n)
        n_sub, t_min, step = self.n_substeps, self._t_min_list, mujoco.mj_step
        fdof, fcol, sticky = self._fdof, self._fcol, self._fdof.size > 0
        status, fault_joint, k_stop = Status.OK, 0, k_end

        t_wall = time.perf_counter()
        for k in range(k0, k_end):
            if slow_probe and k % every == 0:
                C[k, 4] = probe.measure(model, data, C[k, 0:2], C[k, 2:4])
            refused = -1
            for ctl, sl, qv, qdv, tav, qrg, qdrg, qddrg, ls, lc, rs, ffg in rt:
                if rs and change[k]:
                    ctl.reset_s()  # a contact change: restart the ISS s (the TDE keeps its past)
                try:
                    tau[sl] = ctl.torque(qv, qdv, qrg[k], qdrg[k], qddrg[k], tav)
                except NonFiniteError as exc:  # a non-finite state, or a torque overflowing
                    refused = sl.start + min(max(exc.index, 0), sl.stop - sl.start - 1)
                    break
                if ffg is not None:
                    tau[sl] += ffg[k]
                ls[k] = ctl.s
                lc[k] = ctl.last_correction
            code = pre_step(
                k, st, idx, par, qr, noise, L, log_qpos, qpos, xpos, xmat, ctrl, qfrc, crit, fault
            )
            if refused >= 0 and not code:  # the controller refused: a non-finite tick
                code, fault[0] = Status.NON_FINITE, refused
            if code:
                status, fault_joint, k_stop = Status(code), int(fault[0]), k + 1
                break
            step(model, data, n_sub)
            if data.time < t_min[k]:  # mj_checkAcc reset the data (time back to 0)
                status, fault_joint, k_stop = Status.SOLVER_RESET, -1, k + 1
                break
            if sticky:
                friction_into(
                    k, data.efc_type, data.efc_id, data.efc_force, data.ne, data.nf, fdof, fcol, L
                )
            post_step(k + 1, qpos, qvel, act_force, sdata, idx, par, st, L, lay, C, thr, every)
        self.wall_time_s += time.perf_counter() - t_wall
        self.tick = k_stop
        if status != Status.OK:
            self._fail(status, fault_joint)
        return not self.done

    def _advance_compiled(self, k0: int, k_end: int) -> bool:
        """The ticks k0 .. k_end - 1 as one compiled call and ``mj_step`` each: the same
        stages and arithmetic as the general path of :meth:`advance`, to the bit."""
        model, data, t_min, n_sub, step = (
            self.model,
            self.data,
            self._t_min_list,  # Python floats: indexed and compared faster than numpy's
            self.n_substeps,
            mujoco.mj_step,
        )
        A, D, F = self._tables.A, self._tables.D, self._tables.F
        status, fault_joint, k_stop = Status.OK, 0, k_end
        both, mode = SENSE | CONTROL, CONTROL  # the first tick's state is sensed already
        W, base = self._window, self._base  # the summary log's window (0: the whole logs)
        t_wall = time.perf_counter()
        for k in range(k0, k_end):
            kl = k - base  # the tick's row in the logs
            if kl == W:  # the window is full: its last tick's state, then the next window
                self._sense_slow(kl, tick(kl, SENSE, A, D, F))
                self._next_window()
                base, kl, mode = self._base, 0, CONTROL
            code = tick(kl, mode, A, D, F)
            if code:
                code = self._unusual(kl, mode == both, code)
                if code:
                    status, fault_joint, k_stop = Status(code), int(self._fault[0]), k + 1
                    break
            mode = both
            step(model, data, n_sub)
            if data.time < t_min[k]:  # mj_checkAcc reset the data (time back to 0)
                status, fault_joint, k_stop = Status.SOLVER_RESET, -1, k + 1
                break
        else:
            if k_end > k0:  # the state after the last step, for the next call and the logs
                self._sense_slow(k_end - base, tick(k_end - base, SENSE, A, D, F))
        self.wall_time_s += time.perf_counter() - t_wall
        self.tick = k_stop
        if status != Status.OK:
            self._fail(status, fault_joint)
        return not self.done

    def _sense_slow(self, k: int, code: int) -> int:
        """After a compiled sense stage that found the friction rows moved (``code``), the
        general path's sense stage (the row search); returns any other code."""
        if code != CODE_FRICTION_LAYOUT:
            return code
        d, o = self.data, self.options
        if self._feet.max() >= 0:
            feet_into(k - 1, d.geom_xpos, d.geom_xmat, self._feet, self._feet_box, self._C,
                      self._H, self._M)  # fmt: skip
        friction_into(
            k - 1, d.efc_type, d.efc_id, d.efc_force, d.ne, d.nf, self._fdof, self._fcol, self._L
        )
        post_step(
            k, d.qpos, d.qvel, d.actuator_force, d.sensordata, self._idx, self._par, self._st,
            self._L, self._lay, self._C, float(o.contact_threshold_n), int(o.contact_log_every),
        )  # fmt: skip
        return 0

    def _unusual(self, k: int, sensed: bool, code: int) -> int:
        """A tick whose compiled call returned ``code``: the friction rows moved (the sense
        stage then runs here, and the tick again without it), the fuzzy engine refused (its
        error), or a Status code (returned)."""
        if code == CODE_FRICTION_LAYOUT and sensed:
            self._sense_slow(k, code)
            code = tick(k, CONTROL, self._tables.A, self._tables.D, self._tables.F)
        if code == CODE_FIS:
            raise ParameterError(
                f"the fuzzy engine refused the inputs of tick {k + self._base} "
                f"(status {int(self._fault[0])})"
            )
        return code

    def _fail(self, status: Status, fault_joint: int) -> None:
        k_done = self.tick
        # the failing tick's command was never applied
        self._L[3, k_done - 1 - self._base] = self._st[3]
        if fault_joint >= 0:
            joint = self.joint_names[fault_joint]
        else:
            joint = "base" if status.kind == "fell" else "all"
        self.status = status
        self.failure = Failure(
            kind=status.kind, time_s=(k_done - 1) * self.dt_s, joint=joint, reason=REASONS[status]
        )

    def result(self) -> SimResult:
        """Everything logged up to now (views of the run's buffers: later ticks add to them).

        Its ``status`` is ``"running"`` before the run has ended, ``"complete"`` when every
        tick ran, else the failure's kind (``"fell"``, ``"diverged"``)."""
        m = self.tick
        lq, lqd, ltau, ltapp, lcoul, lvisc = self._L
        C = self._C
        r = 0 if self._window else m  # the summary log's window: no whole logs to give
        return SimResult(
            joint_names=self.joint_names,
            dt_s=self.dt_s,
            t_s=np.arange(m) * self.dt_s,
            q=lq[:r],
            qd=lqd[:r],
            q_ref=self._qr[:m],
            qd_ref=self._qdr[:m],
            qdd_ref=self._qddr[:m],
            tau_cmd=ltau[:r],
            tau_applied=ltapp[:r],
            coulomb=lcoul[:r],
            viscous=lvisc[:r],
            noise=self._noise[:m],
            s=self._log_s[:r],
            correction=self._log_corr[:r],
            qpos=self._log_qpos[:r],
            cop_xy=C[:r, 0:2],
            foot_force_n=C[:r, 2:4],
            support_planned=self._support[:m],
            support_measured=C[:r, 4].astype(np.int8),
            sole_height_m=self._H[:r] if self._feet[0, 0] >= 0 else None,
            cop_margin_m=self._M[:r] if self._feet[0, 0] >= 0 else None,
            feet=self.options.foot_geoms,
            logged=not self._window,
            summary=None
            if self._sums is None
            else summary_metrics(self._sums, self._n_summed, self.joint_names),
            status=self.failure.kind if self.failure else "complete" if self.done else "running",
            failure=self.failure,
            n_steps_planned=self.n_ticks,
            wall_time_s=self.wall_time_s,
            config={"options": self.options.to_json(), "n_substeps": self.n_substeps},
        )


def simulate(
    model: mujoco.MjModel,
    reference: Reference,
    groups: Sequence[ControlGroup],
    *,
    rng: np.random.Generator,
    disturbances: Mapping[str, JointDisturbance] | None = None,
    options: SimOptions | None = None,
    initial_qpos: np.ndarray | None = None,
    initial_qvel: np.ndarray | None = None,
) -> SimResult:
    """Run the closed loop to its end and return everything it logged (:class:`ClosedLoop`).

    ``disturbances`` maps a controlled joint to its :class:`JointDisturbance` (others: none).
    A fall or divergence stops the run; the result's ``status`` and ``failure`` say so.
    """
    return ClosedLoop(
        model,
        reference,
        groups,
        rng=rng,
        disturbances=disturbances,
        options=options,
        initial_qpos=initial_qpos,
        initial_qvel=initial_qvel,
    ).run()
