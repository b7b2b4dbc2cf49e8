"""The experiment presets: the paper's left-ankle test and the whole-body walk (paper §3.3).

A preset names the trajectory, the joints under test, their disturbances, the M-bar settings and
how the other joints are held. :func:`prepare` builds what every run of a preset shares (model,
reference, start pose, the model-derived M-bar) once per process; :func:`run_case` runs one
(setting, controller, seed). The same seeds are used for every controller (the noise is drawn
from ``np.random.default_rng(seed)`` in the same order whatever the controller).

Parts this module uses (each checked when first needed; a missing one raises
:class:`PartNotBuiltError`): :mod:`tdcflc.robot` (model), :mod:`tdcflc.gait` (trajectory),
:mod:`tdcflc.control` (controllers and the stability tool).
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import mujoco
import numpy as np

from tdcflc.errors import ParameterError, SimulationError, check_choice
from tdcflc.robot.joints import JOINT_NAMES
from tdcflc.sim.disturbances import PAPER_DISTURBANCE, JointDisturbance
from tdcflc.sim.runner import (
    ControlGroup,
    Reference,
    SimOptions,
    SimResult,
    _actuator_of,
    _joint_id,
    simulate,
)
from tdcflc.sim.servo import PDServo, ServoGains

CONTROLLERS: tuple[str, ...] = ("pd", "tdc", "tdc-ivf", "tdc-tsm", "tdc-flc", "tdc-flc-paper")
"""Controllers compared in every preset (names of :func:`tdcflc.control.make_controller`)."""

PAPER_MBAR = 1.0
"""The paper's scalar M-bar [kg m^2] (§3.3)."""


class PartNotBuiltError(SimulationError):
    """A part of the toolkit this stage needs has not been built yet."""


def need(module: str, attr: str):
    """``module.attr``, or :class:`PartNotBuiltError` naming what is missing."""
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        raise PartNotBuiltError(f"{module} not built yet ({exc})") from None
    if not hasattr(mod, attr):
        raise PartNotBuiltError(f"{module}.{attr} not built yet")
    return getattr(mod, attr)


# --------------------------------------------------------------------------- presets
@dataclass(frozen=True, kw_only=True)
class Setting:
    """One M-bar / torque-limit setting of a preset."""

    name: str
    description: str
    mbar: str
    """"model": derived from the model by the stability tool; "paper": the paper's 1.0."""
    torque_limit_nm: float | None
    """Limit of the joints under test [N m]; None = unlimited (the paper's Simscape model)."""

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "mbar": self.mbar,
            "torque_limit_nm": self.torque_limit_nm,
        }


@dataclass(frozen=True, kw_only=True)
class ExperimentPreset:
    """Everything that defines an experiment (JSON-able through :meth:`to_json`)."""

    name: str
    trajectory: str
    """Name for :func:`tdcflc.gait.default_trajectory`: "one-step" or "walk"."""
    test_joints: tuple[str, ...]
    """Joints under the controller under test (metrics are reported for these)."""
    disturbances: Mapping[str, JointDisturbance]
    settings: tuple[Setting, ...]
    kp: float = 100.0
    """K_P [1/s^2] (paper: 100)."""
    kd: float = 20.0
    """K_D [1/s] (paper: 20)."""
    spring: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    """joint -> (stiffness [N m/rad], damping [N m s/rad]); the spring acts about the joint's
    angle at t = 0 (the operating angle, MuJoCo ``qpos_spring``), never about 0 (SPEC §5)."""
    servo: ServoGains = field(default_factory=ServoGains)
    """PD servo holding the joints not under test."""
    pd_gains: tuple[float, float] | None = (20.0, 0.5)
    """(Kp [N m/rad], Kd [N m s/rad]) of the ``pd`` baseline on the test joints: the stiff
    servo's gains (docs/sim.md). None = ``make_controller``'s Mbar Kp, Mbar Kd (0.54 N m/rad at
    the ankle: too soft, the robot fell in every run)."""
    model_torque_limit_nm: float = 2.5
    """Torque limit of every other joint [N m] (MX-28 stall torque)."""
    mbar_margin: float = 0.25
    """Relative margin below the stability limit for the model-derived M-bar."""
    mbar_samples: int = 12
    """Poses along the trajectory at which the one-step response is sampled."""
    reset_s_on_support_change: bool = False
    """Restart s at each planned support change (against double-support wind-up, SPEC §1)."""
    leak_hz: float = 0.0
    """Leak of s [Hz] of the TDC controllers (``TDC(leak_hz=...)``; 0 = the paper's integral)."""
    quick_duration_s: float | None = None
    """Simulated time of a ``--quick`` run [s]; None = the whole trajectory."""
    failure_max_error_rad: float = 1.0
    design: Mapping[str, float] | None = None
    """Correction parameters (fields of :class:`tdcflc.control.CorrectionDesign`) for this
    preset, from :mod:`tdcflc.sim.tuning` on training seeds; None = ``DEFAULT_DESIGN``."""

    def setting(self, name: str) -> Setting:
        names = tuple(s.name for s in self.settings)
        check_choice(f"setting of preset {self.name!r}", name, names)
        return self.settings[names.index(name)]

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "trajectory": self.trajectory,
            "test_joints": list(self.test_joints),
            "disturbances": {j: d.to_json() for j, d in self.disturbances.items()},
            "settings": [s.to_json() for s in self.settings],
            "kp": self.kp,
            "kd": self.kd,
            "spring": {
                j: {"stiffness_nm_rad": k, "damping_nm_s_rad": b}
                for j, (k, b) in self.spring.items()
            },
            "servo_other_joints": self.servo.to_json(),
            "pd_baseline_gains": None
            if self.pd_gains is None
            else {"kp_nm_rad": self.pd_gains[0], "kd_nm_s_rad": self.pd_gains[1]},
            "model_torque_limit_nm": self.model_torque_limit_nm,
            "mbar_margin": self.mbar_margin,
            "mbar_samples": self.mbar_samples,
            "reset_s_on_support_change": self.reset_s_on_support_change,
            "leak_hz": self.leak_hz,
            "quick_duration_s": self.quick_duration_s,
            "correction_design": None if self.design is None else dict(self.design),
            "control_dt_s": 1e-3,
            "controllers": list(CONTROLLERS),
        }


WHOLE_BODY_DISTURBANCE = JointDisturbance(coulomb_nm=0.3, viscous_nm_s_rad=0.05, noise_power=1e-4)
"""Per joint in the whole-body walk: a tenth of the paper's Coulomb level (3 N m on every joint
would exceed the 2.5 N m motors everywhere), the paper's viscous term, noise power 1e-4
(std 0.32 N m at T_s = 1 ms)."""

PAPER_ANKLE_DESIGN: Mapping[str, float] = MappingProxyType(
    {
        # tdcflc.sim.tuning.tune (4 refinement levels), benchmarks/correction_design.json:
        "ivf_gain": 10.0**2.25,  # 177.8 1/s
        "tsm_gain": 10.0**2.25,  # 177.8
        "tsm_power": 1.0 - 10.0**-1.84375,  # 0.9857
        "flc_gain": 2.0,  # the paper's K
        "flc_s_scale": 10.0**3.21875,  # S_e = 1655 rad/s
        "flc_ds_scale": 10.0**0.4375,  # S_de = 2.738 rad/s
        "flc_u_scale": 10.0**1.6875 * 10.0**3.21875 / 2.0,  # S_u = 40292 rad/s^2 (K S_u/S_e 48.7)
    }
)
"""The corrections' parameters for ``paper-ankle``, chosen by ``tdcflc tune paper-ankle``
(:mod:`tdcflc.sim.tuning`: coarse-to-fine log search on training seeds 1000-1004, lowest RMS
with a torque TV at most 1.2x TDC's; docs/sim.md). K = 2 is the paper's."""

PRESETS: Mapping[str, ExperimentPreset] = MappingProxyType(
    {
        "paper-ankle": ExperimentPreset(
            name="paper-ankle",
            trajectory="one-step",
            test_joints=("l_ankle_pitch",),
            disturbances=MappingProxyType({"l_ankle_pitch": PAPER_DISTURBANCE}),
            spring=MappingProxyType({"l_ankle_pitch": (10.0, 0.1)}),
            design=PAPER_ANKLE_DESIGN,
            settings=(
                Setting(
                    name="mbar-model",
                    description="M-bar from the model's one-step response (stability tool), "
                    "no torque limit on the ankle (as the paper)",
                    mbar="model",
                    torque_limit_nm=None,
                ),
                Setting(
                    name="mbar-paper",
                    description="the paper's M-bar = 1, no torque limit on the ankle",
                    mbar="paper",
                    torque_limit_nm=None,
                ),
                Setting(
                    name="mbar-model-limit2.5",
                    description="model M-bar, the MX-28's 2.5 N m limit on the ankle",
                    mbar="model",
                    torque_limit_nm=2.5,
                ),
            ),
        ),
        "whole-body": ExperimentPreset(
            name="whole-body",
            trajectory="walk",
            test_joints=JOINT_NAMES,
            disturbances=MappingProxyType({j: WHOLE_BODY_DISTURBANCE for j in JOINT_NAMES}),
            settings=(
                Setting(
                    name="mbar-model",
                    description="M-bar from the model's one-step response, 2.5 N m limits",
                    mbar="model",
                    torque_limit_nm=2.5,
                ),
            ),
            # Double-support wind-up guard (docs/sim.md): a leak on s; restarting s at every
            # support change dropped its integral action and raised the mean RMS error 5x.
            reset_s_on_support_change=False,
            leak_hz=0.5,
            quick_duration_s=3.0,
            # alpha = alpha_max / 2 puts the fastest (pelvis) mode's eigenvalue of I - A_d Mbar at
            # 0; at margin 0.25 that mode rings at period 2 and doubles the torque TV (docs/sim.md)
            mbar_margin=0.5,
        ),
    }
)
PRESET_NAMES: tuple[str, ...] = tuple(PRESETS)


def get_preset(name: str) -> ExperimentPreset:
    check_choice("preset", name, PRESET_NAMES)
    return PRESETS[name]


# --------------------------------------------------------------------------- shared set-up
@dataclass(frozen=True)
class Prepared:
    """What every run of a preset shares (built once per process)."""

    preset: ExperimentPreset
    quick: bool
    model_by_limit: Mapping[float | None, mujoco.MjModel]
    reference: Reference
    initial_qpos: np.ndarray
    initial_qvel: np.ndarray
    mbar_model: np.ndarray
    """Model-derived M-bar of the test joints [kg m^2]."""
    mbar_alpha: float
    mbar_rho: float
    other_joints: tuple[str, ...]
    trajectory: object
    options: SimOptions

    def mbar(self, setting: Setting) -> np.ndarray:
        if setting.mbar == "paper":
            return np.full(len(self.preset.test_joints), PAPER_MBAR)
        return self.mbar_model.copy()


def _robot_params(preset: ExperimentPreset):
    RobotParams = need("tdcflc.robot", "RobotParams")
    default = RobotParams()
    # Joint friction loss off on the joints under control (it hides the TDC limit, SPEC §1).
    friction = {
        j: 0.0 if j in preset.test_joints else f
        for j, f in zip(JOINT_NAMES, default.frictionloss, strict=True)
    }
    return RobotParams(
        frictionloss_nm=friction,
        torque_limit_nm=preset.model_torque_limit_nm,
    )


def _set_limit(model: mujoco.MjModel, joints, limit_nm: float | None) -> None:
    for j in joints:
        jid = _joint_id(model, j)
        a = _actuator_of(model, jid, j)  # the runner's look-up: the actuator it drives
        if limit_nm is None:
            model.actuator_ctrllimited[a] = 0
            model.actuator_forcelimited[a] = 0
        else:
            model.actuator_ctrllimited[a] = 1
            model.actuator_forcelimited[a] = 1
            model.actuator_ctrlrange[a] = (-limit_nm, limit_nm)
            model.actuator_forcerange[a] = (-limit_nm, limit_nm)
        model.jnt_actfrclimited[jid] = 0


def _apply_springs(model: mujoco.MjModel, preset: ExperimentPreset, q0: Mapping[str, float]):
    for j, (k, b) in preset.spring.items():
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)
        model.jnt_stiffness[jid] = k
        model.qpos_spring[model.jnt_qposadr[jid]] = q0[j]  # about the operating angle
        model.dof_damping[model.jnt_dofadr[jid]] = b


def derive_mbar(model, qpos_T, qvel_T, joints, *, margin: float):
    """Model-derived M-bar of ``joints``: ``alpha diag(M)`` with alpha from the one-step
    responses at the poses ``qpos_T`` by :func:`tdcflc.control.stability.recommend_mbar`.

    The responses come from :func:`tdcflc.robot.inertia.one_step_response` (``mjd_transitionFD``,
    the other actuators' torques held, contacts of the pose, torque limits lifted) with the
    joint friction loss of **every** joint off, as SPEC §1 asks: friction loss hides the
    instability near the limit. (In ``paper-ankle`` the servo joints keep their friction loss in
    the runs; switching it off for the derivation moves M-bar by -0.17 %, docs/sim.md.)
    """
    recommend = need("tdcflc.control.stability", "recommend_mbar")
    one_step_response = need("tdcflc.robot.inertia", "one_step_response")
    A = np.stack(
        [
            one_step_response(model, p, v, joints, frictionloss_off=True)
            for p, v in zip(qpos_T, qvel_T, strict=True)
        ]
    )
    data = mujoco.MjData(model)
    nv = model.nv
    M = np.zeros((nv, nv))
    dofs = [
        int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)])
        for j in joints
    ]
    diag = np.zeros(len(joints))
    for p in qpos_T:
        data.qpos[:] = p
        mujoco.mj_forward(model, data)
        mujoco.mj_fullM(model, data, M)
        diag += np.diag(M)[dofs]
    diag /= len(qpos_T)
    mbar, alpha, rho = recommend(A, margin, diag=diag, kind="response")
    return np.asarray(mbar, dtype=float), float(alpha), float(rho)


def _load_trajectory(name: str):
    default_trajectory = need("tdcflc.gait", "default_trajectory")
    return default_trajectory(name)


@functools.lru_cache(maxsize=8)
def prepare(preset_name: str, quick: bool = False) -> Prepared:
    """Build the shared set-up of ``preset_name`` on its shipped trajectory (cached per process)."""
    preset = get_preset(preset_name)
    return prepare_with(preset, _load_trajectory(preset.trajectory), quick=quick)


def prepare_with(preset: ExperimentPreset, traj, *, quick: bool = False) -> Prepared:
    """Build the shared set-up of ``preset`` on the trajectory ``traj`` (a Trajectory-like object
    with t, joint_names, q, qd, qdd, base_pos, base_quat and optionally support)."""
    build_model = need("tdcflc.robot", "build_model")
    ref = Reference.from_trajectory(traj)
    params = _robot_params(preset)
    base_model = build_model(params)

    qidx = [ref.column(j) for j in JOINT_NAMES]
    nq, nv = base_model.nq, base_model.nv
    free = nq - nv == 1  # one free joint: qpos has 7 base entries, qvel 6
    jq = [
        int(base_model.jnt_qposadr[mujoco.mj_name2id(base_model, mujoco.mjtObj.mjOBJ_JOINT, j)])
        for j in JOINT_NAMES
    ]
    jv = [
        int(base_model.jnt_dofadr[mujoco.mj_name2id(base_model, mujoco.mjtObj.mjOBJ_JOINT, j)])
        for j in JOINT_NAMES
    ]

    def state_at(k: int) -> tuple[np.ndarray, np.ndarray]:
        qpos = base_model.qpos0.copy()
        qvel = np.zeros(nv)
        if free:
            qpos[0:3] = np.asarray(traj.base_pos)[k]
            qpos[3:7] = np.asarray(traj.base_quat)[k]
        qpos[jq] = ref.q[k, qidx]
        qvel[jv] = ref.qd[k, qidx]
        return qpos, qvel

    q0, v0 = state_at(0)
    q0_by_joint = {j: float(ref.q[0, ref.column(j)]) for j in JOINT_NAMES}
    limits = sorted({s.torque_limit_nm for s in preset.settings}, key=lambda x: (x is None, x))
    models = {}
    for lim in limits:
        m = build_model(params)
        _apply_springs(m, preset, q0_by_joint)
        _set_limit(m, preset.test_joints, lim)
        models[lim] = m

    # Sample poses along the trajectory; the stance phase of the ankle dominates.
    T = ref.t_s.size
    ks = np.linspace(0, T - 1, preset.mbar_samples).round().astype(int)
    states = [state_at(int(k)) for k in ks]
    mbar, alpha, rho = derive_mbar(
        models[limits[0]],
        [s[0] for s in states],
        [s[1] for s in states],
        preset.test_joints,
        margin=preset.mbar_margin,
    )
    from tdcflc.sim.detect import FailureCriteria

    options = SimOptions(
        duration_s=preset.quick_duration_s if quick else None,
        criteria=FailureCriteria(max_abs_error_rad=preset.failure_max_error_rad),
    )
    others = tuple(j for j in JOINT_NAMES if j not in preset.test_joints)
    return Prepared(
        preset=preset,
        quick=quick,
        model_by_limit=MappingProxyType(models),
        reference=ref,
        initial_qpos=q0,
        initial_qvel=v0,
        mbar_model=mbar,
        mbar_alpha=alpha,
        mbar_rho=rho,
        other_joints=others,
        trajectory=traj,
        options=options,
    )


ControllerFactory = Callable[..., object]


def default_controller_factory(
    name: str, n: int, *, mbar, dt, kp, kd, torque_limit, design=None, leak_hz=0.0, pd_gains=None
):
    """:func:`tdcflc.control.make_controller`; ``design`` a dict of CorrectionDesign fields,
    ``pd_gains`` the PD baseline's (Kp [N m/rad], Kd [N m s/rad]) or None."""
    make_controller = need("tdcflc.control", "make_controller")
    kw = {}
    if design is not None:
        kw["design"] = need("tdcflc.control", "CorrectionDesign")(**dict(design))
    if pd_gains is not None:
        kw["pd_gains"] = tuple(pd_gains)
    return make_controller(
        name, n, mbar=mbar, dt=dt, kp=kp, kd=kd, torque_limit=torque_limit, leak_hz=leak_hz, **kw
    )


def run_case(
    prepared: Prepared,
    setting: str,
    controller: str,
    seed: int,
    *,
    factory: ControllerFactory = default_controller_factory,
) -> SimResult:
    """One run: ``controller`` on the preset's test joints under ``setting``, noise ``seed``."""
    check_choice("controller", controller, CONTROLLERS)
    preset = prepared.preset
    st = preset.setting(setting)
    if int(seed) < 0:
        raise ParameterError(f"seed must be >= 0, got {seed!r}")
    model = prepared.model_by_limit[st.torque_limit_nm]
    n = len(preset.test_joints)
    ctl = factory(
        controller,
        n,
        mbar=prepared.mbar(st),
        dt=prepared.options.control_dt_s,
        kp=preset.kp,
        kd=preset.kd,
        torque_limit=st.torque_limit_nm,
        design=preset.design,
        leak_hz=preset.leak_hz,
        pd_gains=preset.pd_gains,
    )
    groups = [
        ControlGroup(
            joints=preset.test_joints,
            controller=ctl,
            reset_on_support_change=preset.reset_s_on_support_change,
            label="under test",
        )
    ]
    if prepared.other_joints:
        servo = PDServo(len(prepared.other_joints), preset.servo)
        groups.append(ControlGroup(joints=prepared.other_joints, controller=servo, label="servo"))
    result = simulate(
        model,
        prepared.reference,
        groups,
        rng=np.random.default_rng(int(seed)),
        disturbances=preset.disturbances,
        options=prepared.options,
        initial_qpos=prepared.initial_qpos,
        initial_qvel=prepared.initial_qvel,
    )
    result.config.update(
        {"preset": preset.name, "setting": setting, "controller": controller, "seed": int(seed)}
    )
    return result
