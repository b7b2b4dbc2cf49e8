"""The closed-loop runner: MuJoCo, controllers on joint groups, a reference, joint disturbances.

One control tick (sample period ``L = control_dt_s``, default 1 ms):

1. read q, qd of every joint under control, and the torque the actuators *applied* during the
   previous tick (``actuator_force * gear``, after MuJoCo's clamping: the TDE must see it, SPEC §1);
2. each group's controller computes its torque command from the reference;
3. the disturbances (Coulomb, viscous, noise) go into ``data.qfrc_applied``, the commands into
   ``data.ctrl``; everything is logged into preallocated arrays, and the run is checked for a
   fall or a divergence;
4. ``mj_step`` advances ``control_dt_s / model.opt.timestep`` physics steps (a whole number).

The per-joint work of steps 1 and 3 is compiled (numba), so the Python cost of a tick is the
controllers' calls plus a few attribute look-ups. Contact forces and the centre of pressure are
computed every ``contact_log_every`` ticks (NaN in between).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import mujoco
import numba
import numpy as np

from tdcflc.errors import LookupNameError, ParameterError, check_positive
from tdcflc.sim.detect import REASONS, Failure, FailureCriteria, Status
from tdcflc.sim.disturbances import JointDisturbance, build_table, coulomb_torque

SUPPORT_CODES = {"none": 0, "left": 1, "right": 2, "double": 3}
"""Integer codes of the support phase, in the logs (planned and measured)."""


# --------------------------------------------------------------------------- reference
@dataclass(frozen=True)
class Reference:
    """Joint reference on a time grid: ``q``, ``qd``, ``qdd`` are ``(T, n)`` [rad, rad/s, rad/s^2].

    ``support`` (optional, ``(T,)`` of "left" / "right" / "double") is the planned support phase.
    """

    t_s: np.ndarray
    joint_names: tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    support: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t_s, dtype=float)
        n = len(self.joint_names)
        if t.ndim != 1 or t.size < 1:
            raise ParameterError(f"t_s must be a non-empty 1-D array, got shape {t.shape}")
        for name in ("q", "qd", "qdd"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.shape != (t.size, n):
                raise ParameterError(
                    f"reference {name} must have shape (T, n) = ({t.size}, {n}), got {a.shape}"
                )
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"reference {name} holds non-finite values (NaN or inf)")
        if not np.all(np.isfinite(t)):
            raise ParameterError("reference t_s holds non-finite values (NaN or inf)")
        if t.size > 1 and np.any(np.diff(t) <= 0):
            raise ParameterError("reference t_s must be strictly increasing")
        if self.support is not None:
            sup = np.asarray(self.support)
            if sup.shape != t.shape:
                raise ParameterError(f"support must have shape {t.shape}, got {sup.shape}")
            bad = sorted(set(map(str, np.unique(sup))) - set(SUPPORT_CODES))
            if bad:
                raise ParameterError(
                    f"support labels {bad} are unknown; valid: {', '.join(SUPPORT_CODES)}"
                )

    @classmethod
    def from_trajectory(cls, traj) -> Reference:
        """From a :class:`tdcflc.gait.Trajectory` (fields t, joint_names, q, qd, qdd, support)."""
        support = getattr(traj, "support", None)
        return cls(
            t_s=np.asarray(traj.t, dtype=float),
            joint_names=tuple(traj.joint_names),
            q=np.asarray(traj.q, dtype=float),
            qd=np.asarray(traj.qd, dtype=float),
            qdd=np.asarray(traj.qdd, dtype=float),
            support=None if support is None else np.asarray(support),
        )

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1] - self.t_s[0])

    def column(self, joint: str) -> int:
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise LookupNameError(
                f"joint {joint!r} is not in the reference; it has: {', '.join(self.joint_names)}"
            ) from None

    def on_grid(
        self, dt_s: float, n_steps: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd, support codes) on ``t = k dt_s``, k < n_steps (linear interpolation; the
        support phase by the last sample at or before t)."""
        t0 = self.t_s - self.t_s[0]
        tg = np.arange(n_steps) * dt_s
        if tg[-1] > t0[-1] + 1e-9:
            raise ParameterError(
                f"duration {n_steps * dt_s:.4f} s exceeds the reference ({t0[-1]:.4f} s)"
            )
        same = t0.size >= n_steps and np.allclose(t0[:n_steps], tg, atol=1e-12)
        if same:
            out = [
                np.ascontiguousarray(a[:n_steps], dtype=float) for a in (self.q, self.qd, self.qdd)
            ]
        else:
            out = [
                np.column_stack([np.interp(tg, t0, a[:, j]) for j in range(a.shape[1])])
                for a in (np.asarray(self.q), np.asarray(self.qd), np.asarray(self.qdd))
            ]
        codes = np.zeros(n_steps, dtype=np.int8)
        if self.support is not None:
            idx = np.clip(np.searchsorted(t0, tg + 1e-12, side="right") - 1, 0, t0.size - 1)
            lab = np.asarray(self.support)[idx]
            for name, code in SUPPORT_CODES.items():
                codes[lab == name] = code
        return out[0], out[1], out[2], codes


# --------------------------------------------------------------------------- configuration
@dataclass(frozen=True, kw_only=True)
class ControlGroup:
    """Joints driven by one controller (its ``n`` must equal ``len(joints)``)."""

    joints: tuple[str, ...]
    controller: object
    reset_on_support_change: bool = False
    """Restart the ISS s (eq. 14) when the planned support phase changes (``reset_s()``, or
    ``reset(q, qd, tau_applied)`` for a controller without it), so integral-like corrections
    cannot wind up the internal forces of the double-support closed chain (SPEC §1)."""
    label: str = ""


@dataclass(frozen=True, kw_only=True)
class SimOptions:
    """How a run is simulated and logged."""

    control_dt_s: float = 1e-3
    """Control sample period L [s]; a whole multiple of ``model.opt.timestep``."""
    duration_s: float | None = None
    """Simulated time [s]; ``None``: the whole reference."""
    criteria: FailureCriteria = field(default_factory=FailureCriteria)
    foot_geoms: tuple[str, str] | None = ("l_sole", "r_sole")
    """(left, right) sole geoms for the per-foot normal force and CoP; ``None`` or missing: off."""
    floor_geom: str = "floor"
    foot_sensors: tuple[str, str] | None = ("l_sole_cop", "r_sole_cop")
    """(left, right) net-force contact sensors, used for the CoP when the model has them."""
    contact_log_every: int = 1
    """Compute contact forces and the CoP every this many ticks."""
    contact_threshold_n: float = 1.0
    """A foot is in contact when its normal force exceeds this [N] (measured support phase)."""

    def __post_init__(self) -> None:
        check_positive("control_dt_s", self.control_dt_s)
        if self.duration_s is not None:
            check_positive("duration_s", self.duration_s)
        check_positive("contact_threshold_n", self.contact_threshold_n, allow_zero=True)
        if int(self.contact_log_every) < 1:
            raise ParameterError(f"contact_log_every must be >= 1, got {self.contact_log_every!r}")

    def to_json(self) -> dict:
        return {
            "control_dt_s": self.control_dt_s,
            "duration_s": self.duration_s,
            "criteria": self.criteria.to_json(),
            "foot_geoms": list(self.foot_geoms) if self.foot_geoms else None,
            "floor_geom": self.floor_geom,
            "foot_sensors": list(self.foot_sensors) if self.foot_sensors else None,
            "contact_log_every": self.contact_log_every,
            "contact_threshold_n": self.contact_threshold_n,
        }


# --------------------------------------------------------------------------- result
@dataclass
class SimResult:
    """Everything one run logged, per control tick (arrays of length ``n_done``).

    Joint arrays are ``(n_done, n)`` in the order of ``joint_names`` (the groups concatenated).
    ``tau_applied[k]`` is the torque the actuators applied during tick k (after clamping).
    """

    joint_names: tuple[str, ...]
    dt_s: float
    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau_cmd: np.ndarray
    tau_applied: np.ndarray
    coulomb: np.ndarray
    viscous: np.ndarray
    noise: np.ndarray
    s: np.ndarray
    correction: np.ndarray
    qpos: np.ndarray
    cop_xy: np.ndarray
    foot_force_n: np.ndarray
    support_planned: np.ndarray
    support_measured: np.ndarray
    status: str
    failure: Failure | None
    n_steps_planned: int
    wall_time_s: float
    config: dict = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return self.status == "complete"

    @property
    def n_done(self) -> int:
        return int(self.t_s.size)

    @property
    def error(self) -> np.ndarray:
        """``q_ref - q`` [rad]."""
        return self.q_ref - self.q

    @property
    def disturbance(self) -> np.ndarray:
        """Total disturbance torque [N m] (Coulomb + viscous + noise)."""
        return self.coulomb + self.viscous + self.noise

    @property
    def base_pos(self) -> np.ndarray:
        return self.qpos[:, 0:3]

    @property
    def base_quat(self) -> np.ndarray:
        return self.qpos[:, 3:7]

    @property
    def real_time_factor(self) -> float:
        return self.n_done * self.dt_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def index(self, joint: str) -> int:
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise LookupNameError(
                f"joint {joint!r} was not under control; valid: {', '.join(self.joint_names)}"
            ) from None

    def to_json(self, joints: Sequence[str] | None = None) -> dict:
        """Status, failure, simulated time, real-time factor, per-joint metrics and the config
        (JSON-able; the logs themselves are not included)."""
        return {
            "status": self.status,
            "failure": self.failure.to_json() if self.failure else None,
            "simulated_s": self.n_done * self.dt_s,
            "real_time_factor": self.real_time_factor,
            "joints": self.metrics(joints),
            "config": dict(self.config),
        }

    def metrics(self, joints: Sequence[str] | None = None) -> dict[str, dict[str, float]]:
        """Per-joint metrics (:func:`tdcflc.sim.metrics.joint_metrics`) over the logged ticks."""
        from tdcflc.sim.metrics import joint_metrics

        names = self.joint_names if joints is None else tuple(joints)
        e = self.error
        return {
            j: joint_metrics(e[:, self.index(j)], self.tau_applied[:, self.index(j)]) for j in names
        }


# --------------------------------------------------------------------------- compiled kernels
# Packed arrays (few arguments: numba checks every argument's type on each call, ~75 ns each):
#   st  (4, n)            q, qd, tau command, tau applied of the controlled joints
#   idx (3, n) int64      qpos address, dof address, actuator id
#   par (4, n)            actuator gear, Coulomb F_c, smoothing v_eps, viscous b
#   L   (6, T, n)         logs of q, qd, tau command, tau applied, Coulomb, viscous
#   C   (T, 5)            CoP x, y [m], left / right normal force [N], measured support code
#   crit (5,)             min base height, min cos(tilt), max |error|, max |qd|, base body id
@numba.njit(cache=True)
def _contacts_into(k, sd, lay, threshold, C):  # pragma: no cover - compiled
    # per foot f: lay[f] = (sensor adr, force offset, torque offset or -1, pos offset); the wrench
    # acts at the force-weighted centroid p, the CoP is where it has no horizontal torque:
    # c = p + (-T_y, T_x) / F_z
    mx = 0.0
    my = 0.0
    total = 0.0
    code = 0
    for f in range(2):
        adr, fo, to, po = lay[f, 0], lay[f, 1], lay[f, 2], lay[f, 3]
        fn = sd[adr + fo + 2]
        if sd[adr] > 0 and fn > 0:
            cx = sd[adr + po]
            cy = sd[adr + po + 1]
            if to >= 0:
                cx -= sd[adr + to + 1] / fn
                cy += sd[adr + to] / fn
            mx += fn * cx
            my += fn * cy
            total += fn
        else:
            fn = 0.0
        C[k, 2 + f] = fn
        if fn > threshold:
            code += 1 + f
    if total > 0:
        C[k, 0] = mx / total
        C[k, 1] = my / total
    C[k, 4] = code


@numba.njit(cache=True)
def _post(k, qpos, qvel, act_force, sd, idx, par, st, L, lay, C, threshold, every):
    # pragma: no cover - compiled. After a step: the state of tick k, the applied torque of
    # tick k - 1, and the contacts of tick k (every ``every`` ticks).
    n = st.shape[1]
    for i in range(n):
        st[0, i] = qpos[idx[0, i]]
        st[1, i] = qvel[idx[1, i]]
        st[3, i] = act_force[idx[2, i]] * par[0, i]
        if k > 0:
            L[3, k - 1, i] = st[3, i]
    if lay.shape[0] == 2 and k < C.shape[0] and k % every == 0:
        _contacts_into(k, sd, lay, threshold, C)


@numba.njit(cache=True)
def _pre(k, st, idx, par, qr, noise, L, log_qpos, qpos, xpos, xmat, ctrl, qfrc, crit, fault):
    # pragma: no cover - compiled. Before a step: log, check, apply disturbances and commands.
    n = st.shape[1]
    for i in range(n):
        L[0, k, i] = st[0, i]
        L[1, k, i] = st[1, i]
        L[2, k, i] = st[2, i]
    for j in range(qpos.size):
        log_qpos[k, j] = qpos[j]
    for i in range(n):
        if not (np.isfinite(st[0, i]) and np.isfinite(st[1, i]) and np.isfinite(st[2, i])):
            fault[0] = i
            return 1
    for i in range(n):
        if abs(qr[k, i] - st[0, i]) > crit[2]:
            fault[0] = i
            return 2
        if abs(st[1, i]) > crit[3]:
            fault[0] = i
            return 3
    base = int(crit[4])
    if base >= 0:
        if xpos[base, 2] < crit[0]:
            fault[0] = -1
            return 4
        if xmat[base, 8] < crit[1]:
            fault[0] = -1
            return 5
    for i in range(n):
        qd = st[1, i]
        c = coulomb_torque(qd, par[1, i], par[2, i])  # F_c sgn(qd), opposing motion
        v = -par[3, i] * qd
        L[4, k, i] = c
        L[5, k, i] = v
        qfrc[idx[1, i]] = c + v + noise[k, i]
        ctrl[idx[2, i]] = st[2, i]
    return 0


# --------------------------------------------------------------------------- model look-ups
def _joint_id(model: mujoco.MjModel, name: str) -> int:
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if jid < 0:
        names = [model.joint(i).name for i in range(model.njnt)]
        raise LookupNameError(f"joint {name!r} is not in the model; it has: {', '.join(names)}")
    if int(model.jnt_type[jid]) not in (
        int(mujoco.mjtJoint.mjJNT_HINGE),
        int(mujoco.mjtJoint.mjJNT_SLIDE),
    ):
        raise ParameterError(f"joint {name!r} must be a hinge or slide joint to be controlled")
    return jid


def _actuator_of(model: mujoco.MjModel, jid: int, name: str) -> int:
    for a in range(model.nu):
        if (
            int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT)
            and model.actuator_trnid[a, 0] == jid
        ):
            return a
    raise ParameterError(f"joint {name!r} has no joint actuator; a controlled joint needs one")


def _base_body(model: mujoco.MjModel) -> int:
    for j in range(model.njnt):
        if int(model.jnt_type[j]) == int(mujoco.mjtJoint.mjJNT_FREE):
            return int(model.jnt_bodyid[j])
    return -1


_CONDATA_SIZES = (1, 3, 3, 1, 3, 3, 3, 3, 3)
"""Sizes of MuJoCo's contact-sensor data fields in mjtConDataField order (found, force, torque,
dist, pos, normal, tangent, linvel, angvel)."""


def _contact_sensor_layout(model: mujoco.MjModel, sid: int) -> tuple[int, int, int] | None:
    """Offsets of (force, torque, pos) in a netforce ``<contact>`` sensor's data (torque -1 when
    absent), or None when the sensor lacks found, force or pos."""
    if int(model.sensor_type[sid]) != int(mujoco.mjtSensor.mjSENS_CONTACT):
        return None
    spec = int(model.sensor_intprm[sid, 0])
    found, force, pos = (
        int(mujoco.mjtConDataField.mjCONDATA_FOUND),
        int(mujoco.mjtConDataField.mjCONDATA_FORCE),
        int(mujoco.mjtConDataField.mjCONDATA_POS),
    )
    if not all(spec >> b & 1 for b in (found, force, pos)) or found != 0:
        return None
    offsets, off = {}, 0
    for bit, size in enumerate(_CONDATA_SIZES):
        if spec >> bit & 1:
            offsets[bit] = off
            off += size
    torque = int(mujoco.mjtConDataField.mjCONDATA_TORQUE)
    return offsets[force], offsets.get(torque, -1), offsets[pos]


class _ContactProbe:
    """Per-foot normal force [N] and CoP [m] on the floor.

    Reads the model's ``<contact reduce="netforce">`` sole sensors when it has them
    (``<foot>_cop`` named in ``SimOptions.foot_sensors``, data: found, force (3, world), pos (3));
    otherwise sums ``mj_contactForce`` over the floor-sole contacts (slower).
    """

    def __init__(self, model: mujoco.MjModel, options: SimOptions) -> None:
        self.enabled = False
        self.sensor_adr = None
        if options.foot_geoms is None:
            return
        if options.foot_sensors is not None:
            sids = [
                mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, s)
                for s in options.foot_sensors
            ]
            layouts = [_contact_sensor_layout(model, i) for i in sids if i >= 0]
            if len(layouts) == 2 and all(lay is not None for lay in layouts):
                self.sensor_adr = [
                    (int(model.sensor_adr[i]), *lay) for i, lay in zip(sids, layouts, strict=True)
                ]
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in options.foot_geoms]
        floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, options.floor_geom)
        if self.sensor_adr is None and (min(ids) < 0 or floor < 0):
            return
        self.enabled = True
        self.left, self.right = ids
        self.floor = floor
        self.threshold = options.contact_threshold_n
        self._f = np.zeros(6)
        self._row = np.full((1, 5), np.nan)
        if self.sensor_adr is not None:
            self._layout = np.array(self.sensor_adr, dtype=np.int64)

    def measure(self, model, data, cop_out, force_out) -> int:
        """Normal force of each foot [N] into ``force_out``, the CoP [m] into ``cop_out`` (left
        as is when no foot is loaded); returns the measured support code (SUPPORT_CODES)."""
        if self.sensor_adr is not None:  # the loop's own compiled kernel: one CoP formula
            row = self._row
            row[:] = np.nan
            _contacts_into(0, data.sensordata, self._layout, self.threshold, row)
            force_out[:] = row[0, 2:4]
            if np.isfinite(row[0, 0]):
                cop_out[:] = row[0, 0:2]
            return int(row[0, 4])
        fl, fr, mx, my = self._from_contacts(model, data)
        force_out[0] = fl
        force_out[1] = fr
        total = fl + fr
        if total > 0:
            cop_out[0] = mx / total
            cop_out[1] = my / total
        lc = fl > self.threshold
        rc = fr > self.threshold
        return 3 if (lc and rc) else 1 if lc else 2 if rc else 0

    def _from_contacts(self, model, data):
        fl = fr = mx = my = 0.0
        f6 = self._f
        for i in range(data.ncon):
            con = data.contact[i]
            g1, g2 = con.geom
            if g1 == self.floor:
                other = g2
            elif g2 == self.floor:
                other = g1
            else:
                continue
            if (other != self.left and other != self.right) or con.efc_address < 0:
                continue
            mujoco.mj_contactForce(model, data, i, f6)
            fn = abs(f6[0] * con.frame[2])
            if other == self.left:
                fl += fn
            else:
                fr += fn
            mx += fn * con.pos[0]
            my += fn * con.pos[1]
        return fl, fr, mx, my


# --------------------------------------------------------------------------- the loop
def _restart_s(controller, q, qd, tau_applied) -> None:
    """Restart the ISS s at a contact change: ``reset_s()`` when the controller has it (the TDE
    keeps its history), else a full ``reset`` from the current state and applied torque."""
    reset_s = getattr(controller, "reset_s", None)
    if reset_s is not None:
        reset_s()
    else:
        controller.reset(q.copy(), qd.copy(), tau_applied.copy())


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
    """Run the closed loop and return everything it logged.

    ``disturbances`` maps a controlled joint to its :class:`JointDisturbance` (others: none).
    The initial state is ``initial_qpos`` (default ``model.qpos0`` with the controlled joints at
    the reference's first sample) and ``initial_qvel`` (default: the reference's first velocity).
    A fall or divergence stops the run; the result's ``status`` and ``failure`` say so.
    """
    options = options or SimOptions()
    disturbances = dict(disturbances or {})
    if not groups:
        raise ParameterError("groups must hold at least one ControlGroup")

    # ---- joints, actuators, reference columns (validated before any work)
    names: list[str] = []
    slices: list[slice] = []
    for g in groups:
        if len(g.joints) == 0:
            raise ParameterError(f"control group {g.label or g} has no joints")
        missing = [
            a for a in ("reset", "torque", "s", "last_correction") if not hasattr(g.controller, a)
        ]
        if missing:
            raise ParameterError(
                f"controller of group {g.label!r} ({type(g.controller).__name__}) lacks "
                f"{', '.join(missing)}; a controller needs reset(q, qd, tau), torque(q, qd, "
                "q_ref, qd_ref, qdd_ref, tau_applied), s and last_correction (tdcflc.control)"
            )
        n_ctrl = getattr(g.controller, "n", len(g.joints))
        if n_ctrl != len(g.joints):
            raise ParameterError(
                f"controller of group {g.label!r} has n={n_ctrl} but the group has "
                f"{len(g.joints)} joints"
            )
        slices.append(slice(len(names), len(names) + len(g.joints)))
        names.extend(g.joints)
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ParameterError(f"joints {dup} are in more than one control group")
    unknown = sorted(set(disturbances) - set(names))
    if unknown:
        raise LookupNameError(
            f"disturbances name joints not under control: {unknown}; controlled: {names}"
        )
    jids = [_joint_id(model, n) for n in names]
    aid = np.array([_actuator_of(model, j, n) for j, n in zip(jids, names, strict=True)], np.int64)
    qadr = np.array([model.jnt_qposadr[j] for j in jids], dtype=np.int64)
    dadr = np.array([model.jnt_dofadr[j] for j in jids], dtype=np.int64)
    gear = np.array([model.actuator_gear[a, 0] for a in aid], dtype=float)
    cols = [reference.column(n) for n in names]

    ratio = options.control_dt_s / model.opt.timestep
    n_sub = round(ratio)
    if n_sub < 1 or abs(ratio - n_sub) > 1e-9 * ratio:
        raise ParameterError(
            f"control_dt_s={options.control_dt_s} must be a whole multiple of the model's "
            f"timestep {model.opt.timestep}"
        )
    dt = options.control_dt_s
    if options.duration_s is None:
        n_steps = int(np.floor(reference.duration_s / dt + 1e-9)) + 1
    else:
        n_steps = max(1, round(options.duration_s / dt))
        if (n_steps - 1) * dt > reference.duration_s + 1e-9:
            raise ParameterError(
                f"duration_s={options.duration_s} exceeds the reference "
                f"({reference.duration_s:.4f} s)"
            )
    q_all, qd_all, qdd_all, support = reference.on_grid(dt, n_steps)
    qr = np.ascontiguousarray(q_all[:, cols])
    qdr = np.ascontiguousarray(qd_all[:, cols])
    qddr = np.ascontiguousarray(qdd_all[:, cols])
    table = build_table(
        [disturbances.get(n, JointDisturbance()) for n in names], dt_s=dt, n_steps=n_steps, rng=rng
    )

    for label, x, size in (
        ("initial_qpos", initial_qpos, model.nq),
        ("initial_qvel", initial_qvel, model.nv),
    ):
        if x is not None and (np.shape(x) != (size,) or not np.all(np.isfinite(x))):
            raise ParameterError(
                f"{label} must be a finite array of shape ({size},) for this model, "
                f"got shape {np.shape(x)}"
            )

    # ---- initial state
    data = mujoco.MjData(model)
    if initial_qpos is not None:
        data.qpos[:] = initial_qpos
    else:
        data.qpos[qadr] = qr[0]
    if initial_qvel is not None:
        data.qvel[:] = initial_qvel
    else:
        data.qvel[dadr] = qdr[0]
    mujoco.mj_forward(model, data)
    base = _base_body(model)
    crit = options.criteria
    min_z = crit.min_height_fraction * float(data.xpos[base, 2]) if base >= 0 else -np.inf
    probe = _ContactProbe(model, options)

    n = len(names)
    st = np.zeros((4, n))
    q, qd, tau, tau_app = st[0], st[1], st[2], st[3]
    idx = np.stack([qadr, dadr, aid]).astype(np.int64)
    par = np.stack([gear, table.coulomb_nm, table.smoothing_rad_s, table.viscous_nm_s_rad])
    noise = table.noise
    fault = np.zeros(1, dtype=np.int64)
    L = np.zeros((6, n_steps, n))
    log_s = np.zeros((n_steps, n))
    log_corr = np.zeros((n_steps, n))
    log_qpos = np.zeros((n_steps, model.nq))
    C = np.full((n_steps, 5), np.nan)
    C[:, 4] = 0.0
    crit_a = np.array(
        [min_z, crit.min_cos_tilt, crit.max_abs_error_rad, crit.max_abs_velocity_rad_s, base]
    )
    lay = np.zeros((0, 4), dtype=np.int64)
    if probe.enabled and probe.sensor_adr is not None:
        lay = np.array(probe.sensor_adr, dtype=np.int64)
    slow_probe = probe.enabled and probe.sensor_adr is None
    every = int(options.contact_log_every)
    thr = float(options.contact_threshold_n)

    qpos, qvel, act_force, sdata = data.qpos, data.qvel, data.actuator_force, data.sensordata
    ctrl, qfrc, xpos, xmat = data.ctrl, data.qfrc_applied, data.xpos, data.xmat
    _post(0, qpos, qvel, act_force, sdata, idx, par, st, L, lay, C, thr, every)
    rt = []
    for g, sl in zip(groups, slices, strict=True):
        g.controller.reset(q[sl].copy(), qd[sl].copy(), None)
        rt.append(
            (
                g.controller,
                sl,
                q[sl],
                qd[sl],
                tau_app[sl],
                qr[:, sl],
                qdr[:, sl],
                qddr[:, sl],
                log_s[:, sl],
                log_corr[:, sl],
                g.reset_on_support_change,
            )
        )
    change = np.zeros(n_steps, dtype=bool)
    change[1:] = support[1:] != support[:-1]
    step = mujoco.mj_step
    status = Status.OK
    fault_joint = 0
    k_done = n_steps
    t_min = data.time + (np.arange(n_steps) + 0.5) * dt  # after step k the clock is past this

    t_wall = time.perf_counter()
    for k in range(n_steps):
        if slow_probe and k % every == 0:
            C[k, 4] = probe.measure(model, data, C[k, 0:2], C[k, 2:4])
        for ctl, sl, qv, qdv, tav, qrg, qdrg, qddrg, ls, lc, rs in rt:
            if rs and change[k]:
                _restart_s(ctl, qv, qdv, tav)
            tau[sl] = ctl.torque(qv, qdv, qrg[k], qdrg[k], qddrg[k], tav)
            ls[k] = ctl.s
            lc[k] = ctl.last_correction
        code = _pre(
            k, st, idx, par, qr, noise, L, log_qpos, qpos, xpos, xmat, ctrl, qfrc, crit_a, fault
        )
        if code:
            status, fault_joint, k_done = Status(code), int(fault[0]), k + 1
            break
        step(model, data, n_sub)
        if data.time < t_min[k]:  # mj_checkAcc reset the data (time back to 0)
            status, fault_joint, k_done = Status.SOLVER_RESET, -1, k + 1
            break
        _post(k + 1, qpos, qvel, act_force, sdata, idx, par, st, L, lay, C, thr, every)
    wall = time.perf_counter() - t_wall
    lq, lqd, ltau, ltapp, lcoul, lvisc = L

    failure = None
    if status != Status.OK:
        ltapp[k_done - 1] = tau_app  # the failing tick's command was never applied
        joint = (
            names[fault_joint] if fault_joint >= 0 else ("base" if status.kind == "fell" else "all")
        )
        failure = Failure(
            kind=status.kind, time_s=(k_done - 1) * dt, joint=joint, reason=REASONS[status]
        )
    m = k_done
    return SimResult(
        joint_names=tuple(names),
        dt_s=dt,
        t_s=np.arange(m) * dt,
        q=lq[:m],
        qd=lqd[:m],
        q_ref=qr[:m],
        qd_ref=qdr[:m],
        qdd_ref=qddr[:m],
        tau_cmd=ltau[:m],
        tau_applied=ltapp[:m],
        coulomb=lcoul[:m],
        viscous=lvisc[:m],
        noise=noise[:m],
        s=log_s[:m],
        correction=log_corr[:m],
        qpos=log_qpos[:m],
        cop_xy=C[:m, 0:2],
        foot_force_n=C[:m, 2:4],
        support_planned=support[:m],
        support_measured=C[:m, 4].astype(np.int8),
        status="complete" if failure is None else failure.kind,
        failure=failure,
        n_steps_planned=n_steps,
        wall_time_s=wall,
        config={"options": options.to_json(), "n_substeps": n_sub},
    )
