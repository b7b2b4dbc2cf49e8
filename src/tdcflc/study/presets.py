"""The experiment presets, as data: the paper's left-ankle test and the whole-body walk (§3.3).

A preset names the trajectory, the joints under test, their disturbances, the M-bar settings and
how the other joints are held; :mod:`tdcflc.study.experiments` builds and runs them. Every preset
compares every registered controller (:func:`tdcflc.control.controller_names`).

A preset is made for a robot (:func:`get_preset`): its joints are named by their role (the
paper's joint is the left leg's ankle pitch, :data:`PAPER_JOINT_ROLE`), its torque limits are the
robot's own (our DARWIN's: the MX-28's 2.5 N m), and its disturbances are the paper's absolute
ones unless the :class:`~tdcflc.study.robots.RobotRef` scales them by the robot's weight times
leg length (docs/study.md, "On another robot").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from functools import lru_cache
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from tdcflc.control import BUILTIN_NAMES
from tdcflc.errors import check_choice
from tdcflc.sim.disturbances import PAPER_DISTURBANCE, JointDisturbance
from tdcflc.sim.hardware import MX64_LIKE
from tdcflc.study.declaration import (
    BENCHMARK_LIMIT_SETTING,
    PAPER_JOINT_ROLE,
    PLANT_VARIANT_CONTROLLERS,
    mbar_controllers,
)
from tdcflc.study.preset_names import LED_PRESET_NAMES, PRESET_NAMES, STUDY_PRESET_NAMES
from tdcflc.study.preset_types import (  # noqa: F401 (re-exported: the presets' API)
    FIGURE_SETS,
    MODEL_LIMITS,
    PAPER_MBAR,
    ExperimentPreset,
    LedPreset,
    LedScenario,
    PresetFeatures,
    Setting,
)
from tdcflc.study.robots import RobotRef, as_robot_ref

if TYPE_CHECKING:
    from tdcflc.robot.description import Robot


def whole_body_disturbance(scale: float = 1.0) -> JointDisturbance:
    """Per joint in the whole-body walk: Coulomb 0.3 N m as the friction constraint (it
    sticks), a tenth of the paper's level (3 N m on every joint would exceed the 2.5 N m motors
    everywhere), the paper's viscous term, noise power 1e-4 at the paper-ankle's T_s = 10 ms
    (std 0.1 N m); ``scale`` multiplies the torques (the noise power by its square)."""
    return scaled_disturbance(
        JointDisturbance(
            coulomb_nm=0.3, viscous_nm_s_rad=0.05, noise_power=1e-4, noise_sample_time_s=0.01
        ),
        scale,
    )


def scaled_disturbance(d: JointDisturbance, scale: float) -> JointDisturbance:
    """``d`` with its Coulomb and viscous torques times ``scale`` and its noise power times
    ``scale`` squared (so the noise's standard deviation scales like the torques)."""
    if scale == 1.0:
        return d
    return dataclasses.replace(
        d,
        coulomb_nm=d.coulomb_nm * scale,
        viscous_nm_s_rad=d.viscous_nm_s_rad * scale,
        noise_power=d.noise_power * scale**2,
    )


WHOLE_BODY_DISTURBANCE = whole_body_disturbance()
"""Per joint in the whole-body walk, the absolute level (:func:`whole_body_disturbance`)."""

TDC_CONTROLLERS: tuple[str, ...] = mbar_controllers(BUILTIN_NAMES)
"""The built-in controllers that use M-bar (every one but the PD baseline)."""

KEY_JOINT_ROLES: tuple[str, ...] = ("hip roll", "hip pitch", "knee", "ankle pitch", "ankle roll")
"""The whole-body report's key joints, by role, left then right for each."""


def _uniform_limit(robot: Robot, joints) -> float | None:
    """The torque limit [N m] shared by ``joints`` (symmetric and equal), else None."""
    lim = robot.torque_limits_nm[robot.joint_indices(joints)]
    hi = float(lim[0, 1])
    if np.all(lim[:, 1] == hi) and np.all(lim[:, 0] == -hi) and np.isfinite(hi):
        return hi
    return None


def paper_ankle(robot: Robot, ref: RobotRef) -> ExperimentPreset:
    """The paper's test (§3.3) on ``robot``'s left ankle pitch: the paper's disturbance (scaled
    as ``ref`` says), the spring about the operating angle, the other joints held by the servo."""
    from tdcflc.study.design_file import design_file_for

    side, role = PAPER_JOINT_ROLE
    j = robot.leg_joint(side, role)
    design_file = design_file_for("paper-ankle", robot)
    s = ref.disturbance_scale()
    others = [n for n in robot.joint_names if n != j]
    ankle_limit = _uniform_limit(robot, [j])
    settings = [
        Setting(
            name="mbar-model",
            description="M-bar from the model's one-step response in contact, no "
            "torque limit on the ankle (as the paper); friction sticks, noise T_s 10 ms",
            mbar="model",
            torque_limit_nm=None,
        ),
        Setting(
            name="mbar-paper",
            description="the paper's M-bar = 1, no torque limit on the ankle (the PD "
            "has no M-bar: its runs are those of mbar-model)",
            mbar="paper",
            torque_limit_nm=None,
            controllers=TDC_CONTROLLERS,
        ),
    ]
    if ankle_limit is not None:
        settings.append(
            Setting(
                name=f"mbar-model-limit{ankle_limit:g}",
                description=f"model M-bar, the ankle servo's {ankle_limit:g} N m limit on the "
                "ankle",
                mbar="model",
                torque_limit_nm=ankle_limit,
            )
        )
    settings += [
        Setting(
            name=BENCHMARK_LIMIT_SETTING,
            description="model M-bar, an MX-64-class servo's "
            f"{MX64_LIKE.actuator.torque_limit_nm:g} N m limit on the ankle (the hardware "
            "study's current-controlled servo); the benchmark's torque-limited comparison, "
            "not run by reproduce",
            mbar="model",
            torque_limit_nm=MX64_LIKE.actuator.torque_limit_nm,
            reproduce=False,
        ),
        Setting(
            name="noise-1ms",
            description="noise held 1 ms (std 3.2 N m): the stance foot is lifted",
            mbar="model",
            torque_limit_nm=None,
            noise_sample_time_s=1e-3,
            controllers=PLANT_VARIANT_CONTROLLERS,
        ),
        Setting(
            name="noise-100ms",
            description="noise held 100 ms (Simulink's default sample time, std 0.32 N m)",
            mbar="model",
            torque_limit_nm=None,
            noise_sample_time_s=0.1,
            controllers=PLANT_VARIANT_CONTROLLERS,
        ),
        Setting(
            name="relay",
            description="paper-like numerics (v0.1.0): explicit 3 sgn(qd) at 1 kHz, noise "
            "held 1 ms; the friction is a relay",
            mbar="model",
            torque_limit_nm=None,
            noise_sample_time_s=1e-3,
            coulomb_model="explicit",
            controllers=PLANT_VARIANT_CONTROLLERS,
        ),
    ]
    return ExperimentPreset(
        name="paper-ankle",
        trajectory="one-step",
        test_joints=(j,),
        disturbances=MappingProxyType({j: scaled_disturbance(PAPER_DISTURBANCE, s)}),
        spring=MappingProxyType({j: (10.0 * s, 0.1 * s)}),
        model_torque_limit_nm=_uniform_limit(robot, others),
        # the corrections' designs: tdcflc tune paper-ankle, shipped in data/designs (our
        # DARWIN's carried over to a robot that ships none)
        design_file=design_file,
        features=PresetFeatures(
            key_joints=(j,),
            figure_runs=(
                ("mbar-model", "tdc"),
                ("mbar-model", "tdc-flc"),
                ("mbar-paper", "tdc"),
                ("relay", "tdc-flc"),
            ),
            figures="ankle",
            frontier=True,
            hardware_boundary_controllers=("tdc", "tdc-flc"),
        ),
        settings=tuple(settings),
        robot=ref,
    )


def whole_body(robot: Robot, ref: RobotRef) -> ExperimentPreset:
    """Every joint of ``robot`` under the controller while it walks (docs/study.md)."""
    joints = robot.joint_names
    limit = _uniform_limit(robot, joints)
    d = whole_body_disturbance(ref.disturbance_scale())
    limits_text = "the model's" if limit is None else f"{limit:g} N m"
    return ExperimentPreset(
        name="whole-body",
        trajectory="walk",
        test_joints=joints,
        disturbances=MappingProxyType({j: d for j in joints}),
        model_torque_limit_nm=limit,
        settings=(
            Setting(
                name="mbar-model",
                description="M-bar from the model's one-step response in contact, "
                f"{limits_text} "
                "limits; friction sticks, noise T_s 10 ms",
                mbar="model",
                torque_limit_nm=limit if limit is not None else MODEL_LIMITS,
            ),
            Setting(
                name="relay",
                description="paper-like numerics (v0.1.0): explicit 0.3 sgn(qd) at 1 kHz on "
                "every joint, noise held 1 ms (TDC-FLC only: the time budget)",
                mbar="model",
                torque_limit_nm=limit if limit is not None else MODEL_LIMITS,
                noise_sample_time_s=1e-3,
                coulomb_model="explicit",
                controllers=("tdc-flc",),
            ),
        ),
        # Double-support wind-up guard (docs/study.md): a leak on s; restarting s at every
        # support change dropped its integral action and raised the mean RMS error 5x.
        reset_s_on_support_change=False,
        leak_hz=0.5,
        quick_duration_s=3.0,
        # 24-joint responses cost ~3 ms each: one training seed, a sample every 0.1 s
        mbar_training_seeds=(1000,),
        mbar_sample_every_s=0.1,
        # alpha = alpha_max / 2 puts the fastest (pelvis) mode's eigenvalue of I - A_d Mbar
        # at 0; at margin 0.25 that mode rings at period 2 and doubles the torque TV
        # (docs/study.md)
        mbar_margin=0.5,
        features=PresetFeatures(
            cop=True,
            key_joints=tuple(
                robot.leg_joint(side, role)
                for role in KEY_JOINT_ROLES
                for side in ("left", "right")
            ),
            figure_runs=(("mbar-model", "tdc-flc"),),
            figures="walk",
            # on the walk plain TDC falls at L >= 4 ms whatever M-bar (its error, not an
            # instability), so the simulated boundary is TDC-FLC's there
            hardware_boundary_controllers=("tdc-flc",),
        ),
        robot=ref,
    )


def partner_tango(robot: Robot, ref: RobotRef) -> LedPreset:
    """A dance led at the hands (issue 28, docs/tango.md): the leader's held-out seeds, every
    joint under TDC or TDC-FLC, the follower's lag, intent accuracy, the interaction force,
    falls, the plant's health and the joints' errors. A led scenario (``features.led``): the
    app runs it through :mod:`tdcflc.tango`, not the sweep."""
    limit = _uniform_limit(robot, robot.joint_names)
    led = LedScenario()
    return LedPreset(
        name="partner-tango",
        description="the follower led at the hands by a seeded leader (forward, back, side, "
        "pause, ocho), its steps planned online (ZMP preview), every joint under the "
        "controller; no joint disturbance (the lead is the disturbance)",
        test_joints=robot.joint_names,
        settings=(
            Setting(
                name="led",
                description="M-bar from the model at the standing pose (margin 0.5), the "
                "robot's torque limits, a 0.5 Hz leak on s",
                mbar="model",
                torque_limit_nm=limit if limit is not None else MODEL_LIMITS,
                controllers=led.controllers,
            ),
        ),
        features=PresetFeatures(
            key_joints=tuple(
                robot.leg_joint(side, role)
                for role in KEY_JOINT_ROLES
                for side in ("left", "right")
            ),
            figure_runs=(("led", led.figure_controller),),
            figures="led",
            led=led,
        ),
        robot=ref,
    )


_BUILDERS = {"paper-ankle": paper_ankle, "whole-body": whole_body, "partner-tango": partner_tango}
assert tuple(_BUILDERS) == STUDY_PRESET_NAMES, "study/preset_names.py lists every preset"
assert LED_PRESET_NAMES == STUDY_PRESET_NAMES[len(PRESET_NAMES) :]


def get_preset(name: str, robot=None) -> ExperimentPreset | LedPreset:
    """Preset ``name`` made for ``robot`` (a :class:`~tdcflc.study.robots.RobotRef`, a shipped
    robot's name, a .toml path, a Robot; None: our DARWIN); a led scenario's is a
    :class:`LedPreset` (its ``features.led`` says so)."""
    check_choice("preset", name, STUDY_PRESET_NAMES)
    return _preset(name, as_robot_ref(robot))


@lru_cache(maxsize=32)
def _preset(name: str, ref: RobotRef) -> ExperimentPreset | LedPreset:
    return _BUILDERS[name](ref.load(), ref)


class _DarwinPresets(Mapping):
    """``PRESETS``: the presets made for our DARWIN, each on first use (so that importing this
    module does not compile a model)."""

    def __getitem__(self, name: str) -> ExperimentPreset:
        if name not in PRESET_NAMES:
            raise KeyError(name)
        return get_preset(name)

    def __iter__(self):
        return iter(PRESET_NAMES)

    def __len__(self) -> int:
        return len(PRESET_NAMES)


PRESETS: Mapping[str, ExperimentPreset] = _DarwinPresets()
