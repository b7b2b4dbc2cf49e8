"""Build and run the experiment presets (:mod:`tdcflc.study.presets`).

:func:`prepare` builds what every run of a preset shares (model, reference, start pose, the
model-derived M-bar) once per process; :func:`run_case` runs one (setting, controller, seed).
The same seeds are used for every controller (the noise is drawn from
``np.random.default_rng(seed)`` in the same order whatever the controller).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import mujoco
import numpy as np

from tdcflc.control import controller_names
from tdcflc.errors import ParameterError, SimulationError, check_choice
from tdcflc.sim.detect import FailureCriteria
from tdcflc.sim.health import HealthTargets, SoleHeights, failed_targets, plant_health
from tdcflc.sim.lookup import actuator_of, joint_id
from tdcflc.sim.loop import ClosedLoop, simulate
from tdcflc.sim.mbar import MbarDerivation, derive_mbar_in_contact
from tdcflc.sim.online import HealthWatch
from tdcflc.sim.options import ControlGroup, SimOptions
from tdcflc.sim.reference import Reference
from tdcflc.sim.result import SimResult
from tdcflc.sim.servo import PDServo
from tdcflc.study import nominal as nominal_run
from tdcflc.study.factories import ControllerFactory, default_controller_factory
from tdcflc.study.presets import (
    PAPER_MBAR,
    PRESET_NAMES,
    PRESETS,
    ExperimentPreset,
    Setting,
    get_preset,
)
from tdcflc.study.robots import RobotRef, as_robot_ref, trajectory_for

__all__ = [
    "PRESETS",
    "PRESET_NAMES",
    "ExperimentPreset",
    "Prepared",
    "RobotRef",
    "Setting",
    "controller_names",
    "default_controller_factory",
    "get_preset",
    "loop_case",
    "prepare",
    "prepare_with",
    "run_case",
    "set_torque_limit",
]


@dataclass(frozen=True)
class Prepared:
    """What every run of a preset shares (built once per process)."""

    preset: ExperimentPreset
    quick: bool
    model_by_limit: Mapping[float | None, mujoco.MjModel]
    reference: Reference
    """The plan, with its inverse-dynamics torques (``tau_ff_nm``) for the servo-held joints."""
    initial_qpos: np.ndarray
    """The plan's first pose, the base lowered onto the floor as it settles (feet loaded)."""
    initial_qvel: np.ndarray
    mbar_model: np.ndarray
    """Model-derived M-bar of the test joints [kg m^2]."""
    mbar_alpha: float
    mbar_rho: float
    other_joints: tuple[str, ...]
    trajectory: object
    options: SimOptions
    mbar_derivation: MbarDerivation | None = None
    nominal_health: dict | None = None
    """Plant health of the nominal run (every joint following the plan, no disturbance)."""
    planned_sole_heights: np.ndarray | None = None
    """(T, 2) heights [m] of the left and right sole in the plan's kinematics."""
    sole_heights: SoleHeights | None = None
    health_targets: HealthTargets = field(default_factory=HealthTargets)
    robot: object = None
    """The :class:`~tdcflc.robot.Robot` the runs are of (``preset.robot`` says how it was
    given)."""

    def mbar(self, setting: Setting) -> np.ndarray:
        if setting.mbar == "paper":
            return np.full(len(self.preset.test_joints), PAPER_MBAR)
        return self.mbar_model.copy()


def preset_options(preset: ExperimentPreset, quick: bool) -> SimOptions:
    """The SimOptions of ``preset``'s runs on its robot (its feet; the quick duration)."""
    return SimOptions.for_robot(
        preset.robot.load(),
        duration_s=preset.quick_duration_s if quick else None,
        criteria=FailureCriteria(max_abs_error_rad=preset.failure_max_error_rad),
    )


def base_model(robot, preset: ExperimentPreset) -> mujoco.MjModel:
    """The robot's model for ``preset``: the joints under test get their dry friction from
    their disturbance (the loop sets it on its copy of the model), none from the model; every
    other joint keeps the model's (and its torque limits)."""
    m = robot.build_model()
    for j in preset.test_joints:
        m.dof_frictionloss[m.jnt_dofadr[joint_id(m, j)]] = 0.0
    return m


def set_torque_limit(model: mujoco.MjModel, joints, limit_nm: float | None) -> None:
    """Limit ``joints`` of ``model`` (in place) to +-``limit_nm`` [N m] (ctrl and force range);
    None lifts their limits; ``"model"`` keeps the model's own."""
    if isinstance(limit_nm, str):
        return
    for j in joints:
        jid = joint_id(model, j)
        a = actuator_of(model, jid, j)  # the loop's look-up: the actuator it drives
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


_PREPARED: dict[tuple, Prepared] = {}
_PREPARED_MAX = 8


def prepare(preset_name: str, quick: bool = False, robot=None) -> Prepared:
    """Build the shared set-up of ``preset_name`` on ``robot``'s trajectory (cached per process).

    ``robot``: a :class:`~tdcflc.study.robots.RobotRef` (a robot and the disturbance scaling),
    a shipped robot's name, a ``.toml`` path or a Robot; None: our DARWIN.
    """
    ref = as_robot_ref(robot)
    key = (preset_name, bool(quick), ref.key)
    hit = _PREPARED.get(key)
    if hit is None:
        preset = get_preset(preset_name, ref)
        hit = prepare_with(preset, trajectory_for(preset.trajectory, ref.load()), quick=quick)
        if len(_PREPARED) >= _PREPARED_MAX:
            _PREPARED.pop(next(iter(_PREPARED)))
        _PREPARED[key] = hit
    return hit


prepare.cache_clear = _PREPARED.clear  # as functools' caches have it


def prepare_with(preset: ExperimentPreset, traj, *, quick: bool = False) -> Prepared:
    """Build the shared set-up of ``preset`` (on its robot, ``preset.robot``) on the trajectory
    ``traj`` (a :class:`tdcflc.gait.Trajectory`): models, the reference with its
    inverse-dynamics torques, the settled start, the nominal run (every joint following the
    plan, no disturbance: its plant health and the states in contact that M-bar is derived
    from)."""
    robot = preset.robot.load()
    joints = robot.joint_names
    ref = Reference.from_trajectory(traj)
    missing = [j for j in joints if j not in ref.joint_names]
    if missing:
        raise ParameterError(
            f"the trajectory has no column for joints {missing} of robot {robot.name!r} "
            f"(its columns: {', '.join(ref.joint_names)})"
        )
    model0 = base_model(robot, preset)
    ref = dataclasses.replace(ref, tau_ff_nm=nominal_run.feedforward(model0, traj, ref, robot))

    qidx = [ref.column(j) for j in joints]
    nv = model0.nv
    free = robot.floating
    jq, jv = robot.qpos_indices, robot.dof_indices
    qpos0 = model0.qpos0.copy()
    qvel0 = np.zeros(nv)
    if free:
        qpos0[0:3] = np.asarray(traj.base_pos)[0]
        qpos0[3:7] = np.asarray(traj.base_quat)[0]
    qpos0[jq] = ref.q[0, qidx]
    qvel0[jv] = ref.qd[0, qidx]

    q0_by_joint = {j: float(ref.q[0, ref.column(j)]) for j in joints}
    limits = sorted(
        {s.torque_limit_nm for s in preset.settings},
        key=lambda x: (x is None, isinstance(x, str), x if isinstance(x, float | int) else 0.0),
    )
    models = {}
    for lim in limits:
        m = base_model(robot, preset)
        _apply_springs(m, preset, q0_by_joint)
        set_torque_limit(m, preset.test_joints, lim)
        models[lim] = m
    model = models[limits[0]]
    if free:
        qpos0 = nominal_run.settled_start(model, ref, preset, qpos0, qvel0, joints)

    # The plan's sole heights, and the nominal run: every joint following the plan.
    sole_heights = SoleHeights.for_robot(model, robot)
    T = ref.t_s.size
    plan_qpos = np.repeat(qpos0[None, :], T, axis=0)
    if free:
        plan_qpos[:, 0:3] = np.asarray(traj.base_pos)
        plan_qpos[:, 3:7] = np.asarray(traj.base_quat)
    plan_qpos[:, jq] = ref.q[:, qidx]
    planned = sole_heights(plan_qpos)
    nominal_ref, groups = nominal_run.nominal_groups(preset, ref, preset.servo, joints)
    sim_options = SimOptions.for_robot(robot)
    nominal = simulate(model, nominal_ref, groups, rng=np.random.default_rng(0),
                       initial_qpos=qpos0, initial_qvel=qvel0, options=sim_options)  # fmt: skip
    if not nominal.complete:
        raise SimulationError(
            f"preset {preset.name!r}: the nominal run (every joint following the plan, no "
            f"disturbance) failed: {nominal.failure}"
        )
    targets = HealthTargets()
    nominal_health = plant_health(
        nominal, test_joints=preset.test_joints, sole_heights=sole_heights,
        planned_heights_m=planned, targets=targets,
    )  # fmt: skip
    nominal_health["failed_targets"] = failed_targets(nominal_health, targets, nominal=True)

    # M-bar from the one-step responses at states the plant visits (feet in contact): the
    # nominal run, and the plan-following servo under the preset's disturbance on training seeds
    # (the stance foot rocks there, and the ankle's one-step inertia drops to a third).
    runs = [nominal]
    for seed in preset.mbar_training_seeds:
        runs.append(
            simulate(model, nominal_ref, groups, rng=np.random.default_rng(seed),
                     disturbances=preset.disturbances, initial_qpos=qpos0, initial_qvel=qvel0,
                     options=sim_options)
        )  # fmt: skip
    soles = tuple(robot.sole(side).geoms for side in ("left", "right"))
    states = [nominal_run.states_in_contact(model, r, preset.mbar_sample_every_s, strict=i == 0,
                                            joints=joints, soles=soles,
                                            floor=robot.floor_geom)
              for i, r in enumerate(runs)]  # fmt: skip
    parts = zip(*[s[:5] for s in states], strict=True)
    qpos_s, qvel_s, ctrl_s, sup_s, t_s = (np.concatenate(x) for x in parts)
    deriv = derive_mbar_in_contact(
        model, qpos_s, qvel_s, ctrl_s, sup_s, t_s, preset.test_joints, margin=preset.mbar_margin,
        dropped=sum(s[5] for s in states), soles=soles, floor=robot.floor_geom,
    )  # fmt: skip

    options = preset_options(preset, quick)
    others = tuple(j for j in joints if j not in preset.test_joints)
    return Prepared(
        preset=preset,
        quick=quick,
        model_by_limit=MappingProxyType(models),
        reference=ref,
        initial_qpos=qpos0,
        initial_qvel=qvel0,
        mbar_model=deriv.mbar,
        mbar_alpha=deriv.alpha,
        mbar_rho=deriv.rho,
        other_joints=others,
        trajectory=traj,
        options=options,
        mbar_derivation=deriv,
        nominal_health=nominal_health,
        planned_sole_heights=planned,
        sole_heights=sole_heights,
        health_targets=targets,
        robot=robot,
    )


def preset_factory(preset: ExperimentPreset) -> ControllerFactory:
    """The factory the runs of ``preset`` use by default: with a ``design_file``, the shipped
    design file's default designs (``tdcflc tune``: every family's; a controller that follows a
    family, ``tdc-flc-paper``, runs at its design: the printed rules at the tuned FLC's scales),
    else the registry's :func:`default_controller_factory` with the preset's ``design``."""
    if preset.design_file is None:
        return default_controller_factory
    return _file_factory(preset.design_file)


@functools.lru_cache(maxsize=4)
def _file_factory(name: str) -> ControllerFactory:
    from tdcflc.study.design_file import load_design_file
    from tdcflc.study.families import designs_factory

    return designs_factory(load_design_file(preset=name)["defaults"])


def run_case(
    prepared: Prepared,
    setting: str,
    controller: str,
    seed: int,
    *,
    factory: ControllerFactory | None = None,
    log: str | None = None,
) -> SimResult:
    """One run: ``controller`` on the preset's test joints under ``setting``, noise ``seed``.

    ``log``: ``"summary"`` keeps no whole logs (``SimOptions.log``; the metrics, the plant
    health and the CoP check counted as the run goes, :mod:`tdcflc.sim.online`), ``"full"``
    every tick's (figures, ``--save``); None: the prepared options' (``"full"``)."""
    loop = loop_case(prepared, setting, controller, seed, factory=factory, log=log)
    preset = prepared.preset
    friction = {j: d.coulomb_nm for j, d in preset.disturbances_for(setting).items() if d.sticks}
    health = {"test_joints": tuple(preset.test_joints), "sole_heights": prepared.sole_heights,
              "planned_heights_m": prepared.planned_sole_heights, "friction_nm": friction,
              "targets": prepared.health_targets}  # fmt: skip
    counted = prepared.sole_heights is not None and loop.options.log == "summary"
    if counted:
        loop.watch_health(HealthWatch(**health))
    result = loop.run()
    result.config.update(
        {"preset": preset.name, "setting": setting, "controller": controller, "seed": int(seed)}
    )
    if counted:
        result.cop = loop.cop()
    if prepared.sole_heights is not None and result.n_done > 1:
        result.health = loop.health(result) if counted else plant_health(result, **health)
    return result


def loop_case(
    prepared: Prepared,
    setting: str,
    controller: str,
    seed: int,
    *,
    factory: ControllerFactory | None = None,
    data: mujoco.MjData | None = None,
    log: str | None = None,
) -> ClosedLoop:
    """The :class:`ClosedLoop` of :func:`run_case`, built and not yet run (``tdcflc view`` steps
    it live); ``data``: the ``MjData`` to run in (a viewer's), see :class:`ClosedLoop`;
    ``log``: the run's ``SimOptions.log`` (None: the prepared options')."""
    check_choice("controller", controller, controller_names(benchmark=True))
    options = prepared.options if log is None else dataclasses.replace(prepared.options, log=log)
    preset = prepared.preset
    st = preset.setting(setting)
    if int(seed) < 0:
        raise ParameterError(f"seed must be >= 0, got {seed!r}")
    model = prepared.model_by_limit[st.torque_limit_nm]
    n = len(preset.test_joints)
    factory = preset_factory(preset) if factory is None else factory
    ctl = factory(
        controller,
        n,
        mbar=prepared.mbar(st),
        dt_s=prepared.options.control_dt_s,
        kp=preset.kp,
        kd=preset.kd,
        torque_limit_nm=st.torque_limit_nm,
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
        groups.append(
            ControlGroup(
                joints=prepared.other_joints,
                controller=servo,
                feedforward=preset.servo_feedforward,
                label="servo",
            )
        )
    return ClosedLoop(
        model,
        prepared.reference,
        groups,
        rng=np.random.default_rng(int(seed)),
        disturbances=preset.disturbances_for(setting),
        options=options,
        initial_qpos=prepared.initial_qpos,
        initial_qvel=prepared.initial_qvel,
        data=data,
    )
