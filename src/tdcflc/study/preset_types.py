"""The data a preset is made of: :class:`ExperimentPreset`, its :class:`Setting` and
:class:`PresetFeatures` (the presets themselves, made for a robot: :mod:`tdcflc.study.presets`,
which re-exports these)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field

from tdcflc.control import controller_names
from tdcflc.errors import ParameterError, check_choice, check_positive
from tdcflc.sim.disturbances import COULOMB_MODELS, JointDisturbance
from tdcflc.sim.servo import ServoGains
from tdcflc.study.robots import RobotRef

PAPER_MBAR = 1.0
"""The paper's scalar M-bar [kg m^2] (§3.3)."""

MODEL_LIMITS = "model"
"""A setting's ``torque_limit_nm`` that keeps the model's own limits of the joints under test
(a robot whose joints' limits differ)."""


@dataclass(frozen=True, kw_only=True)
class Setting:
    """One setting of a preset: M-bar, torque limit, and optional changes of the disturbance."""

    name: str
    description: str
    mbar: str
    """"model": derived from the model by the stability tool; "paper": the paper's 1.0."""
    torque_limit_nm: float | str | None
    """Limit of the joints under test [N m]; None = unlimited (the paper's Simscape model);
    :data:`MODEL_LIMITS` = the model's own."""
    noise_sample_time_s: float | None = None
    """Replaces the noise sample time T_s [s] of every joint's disturbance (None: the preset's)."""
    coulomb_model: str | None = None
    """Replaces the Coulomb model of every joint's disturbance ("frictionloss" or "explicit")."""
    controllers: tuple[str, ...] | None = None
    """The controllers run in this setting (None: every registered controller)."""
    reproduce: bool = True
    """Run by ``tdcflc reproduce`` (and a sweep's ``settings = "all"``); False: a setting that
    the benchmark and ``tdcflc run``/``sweep`` use when named (the torque-limited comparison)."""

    def __post_init__(self) -> None:
        check_choice("setting mbar", self.mbar, ("model", "paper"))
        if isinstance(self.torque_limit_nm, str):
            check_choice("torque_limit_nm", self.torque_limit_nm, (MODEL_LIMITS,))
        elif self.torque_limit_nm is not None:
            check_positive("torque_limit_nm", self.torque_limit_nm)
        if self.noise_sample_time_s is not None:
            check_positive("noise_sample_time_s", self.noise_sample_time_s)
        if self.coulomb_model is not None:
            check_choice("coulomb_model", self.coulomb_model, COULOMB_MODELS)
        if self.controllers is not None:
            valid = controller_names()
            for c in self.controllers:
                check_choice(f"controller of setting {self.name!r}", c, valid)

    def disturbance(self, d: JointDisturbance) -> JointDisturbance:
        """``d`` with this setting's changes."""
        changes = {}
        if self.noise_sample_time_s is not None:
            changes["noise_sample_time_s"] = self.noise_sample_time_s
        if self.coulomb_model is not None:
            changes["coulomb_model"] = self.coulomb_model
        return dataclasses.replace(d, **changes) if changes else d

    def controller_list(self) -> tuple[str, ...]:
        return tuple(self.controllers) if self.controllers is not None else controller_names()

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "mbar": self.mbar,
            "torque_limit_nm": self.torque_limit_nm,
            "noise_sample_time_s": self.noise_sample_time_s,
            "coulomb_model": self.coulomb_model,
            "controllers": list(self.controller_list()),
        } | ({} if self.reproduce else {"reproduce": False})


FIGURE_SETS: tuple[str, ...] = ("ankle", "walk", "led")
"""The figure sets a preset may declare (:class:`PresetFeatures` ``figures``)."""


@dataclass(frozen=True, kw_only=True)
class LedScenario:
    """A led scenario's runs (a dance led at the hands, :mod:`tdcflc.tango`, run by the app:
    the study does not import the tango): its controllers, the leader's held-out seeds and
    each run's simulated time, for ``tdcflc reproduce`` and its ``--quick``.

    Attributes:
        controllers: The joint controllers compared while led (every joint runs one).
        seeds: Leader seeds (held out: never used in the follower's design, docs/tango.md).
        duration_s: Simulated time of each run [s].
        quick_seeds: ``--quick``'s seeds.
        quick_duration_s: ``--quick``'s simulated time [s].
        figure_controller: Whose first-seed run the figures show.
    """

    controllers: tuple[str, ...] = ("tdc", "tdc-flc")
    seeds: tuple[int, ...] = (1000, 1001)
    duration_s: float = 5.0
    quick_seeds: tuple[int, ...] = (1000,)
    quick_duration_s: float = 5.0
    figure_controller: str = "tdc-flc"

    def __post_init__(self) -> None:
        valid = controller_names()
        for c in self.controllers:
            check_choice("led scenario controller", c, valid)
        check_choice("figure_controller", self.figure_controller, self.controllers)
        check_positive("duration_s", self.duration_s)
        check_positive("quick_duration_s", self.quick_duration_s)
        if not self.seeds or not self.quick_seeds:
            raise ParameterError(
                f"a led scenario needs seeds and quick_seeds, got {self.seeds!r} and "
                f"{self.quick_seeds!r}"
            )

    def runs(self, quick: bool) -> tuple[tuple[int, ...], float]:
        """(seeds, duration [s]) of a ``quick`` or a full run."""
        if quick:
            return self.quick_seeds, self.quick_duration_s
        return self.seeds, self.duration_s

    def to_json(self) -> dict:
        return {
            "controllers": list(self.controllers),
            "seeds": list(self.seeds),
            "duration_s": self.duration_s,
            "quick_seeds": list(self.quick_seeds),
            "quick_duration_s": self.quick_duration_s,
            "figure_controller": self.figure_controller,
        }


@dataclass(frozen=True, kw_only=True)
class PresetFeatures:
    """What a preset's runs compute and show beyond the metrics every run has: the one place
    where a preset's behaviour is switched on (nothing else branches on a preset's name).

    Attributes:
        cop: The runs carry the CoP's margin to the support polygon of the loaded feet
            (results.json ``cop``, the sweep rows' ``cop.*``; it costs ~5 % of a paper-ankle
            run, so only where it is reported).
        key_joints: The joints of the report's main table (None: the test joints).
        figure_runs: (setting, controller) whose seed-``FIGURE_SEED`` run keeps its full logs
            for the figures.
        figures: The figure set drawn from those runs: "ankle" (the paper's Figs. 6-9 of one
            joint) or "walk" (ZMP against CoP, joint errors, filmstrip and video); None: none.
        frontier: The corrections are compared at matched chattering on this preset (the
            held-out frontier, from its design file).
        hardware_boundary_controllers: Whose stability boundary the hardware study simulates.
        led: A led scenario (a dance led at the hands, run by :mod:`tdcflc.tango`, not the
            sweep); None: a trajectory's Monte Carlo.
    """

    cop: bool = False
    key_joints: tuple[str, ...] | None = None
    figure_runs: tuple[tuple[str, str], ...] = ()
    figures: str | None = None
    frontier: bool = False
    hardware_boundary_controllers: tuple[str, ...] = ()
    led: LedScenario | None = None

    def __post_init__(self) -> None:
        if self.figures is not None:
            check_choice("figures", self.figures, FIGURE_SETS)

    def to_json(self, preset: ExperimentPreset) -> dict:
        return {
            "cop": self.cop,
            "key_joints": list(self.key_joints or preset.test_joints),
            "figure_runs": [list(r) for r in self.figure_runs],
            "figures": self.figures,
            "frontier": self.frontier,
            "hardware_boundary_controllers": list(self.hardware_boundary_controllers),
            **({} if self.led is None else {"led": self.led.to_json()}),
        }


def setting_named(preset, name: str) -> Setting:
    """The setting ``name`` of ``preset`` (anything with ``name`` and ``settings``), or a clear
    error naming the valid ones."""
    names = tuple(s.name for s in preset.settings)
    check_choice(f"setting of preset {preset.name!r}", name, names)
    return preset.settings[names.index(name)]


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
    angle at t = 0 (the operating angle, MuJoCo ``qpos_spring``), never about 0 (docs/references.md
    R10)."""
    servo: ServoGains = field(default_factory=ServoGains)
    """PD servo of the joints not under test (with the plan's inverse-dynamics feed-forward
    when ``servo_feedforward``: the joints follow the plan like Simscape's prescribed motion)."""
    servo_feedforward: bool = True
    """Add the plan's inverse dynamics (``gait.replay.support_feedforward``) to the servo."""
    pd_gains: tuple[float, float] | None = (20.0, 0.5)
    """(Kp [N m/rad], Kd [N m s/rad]) of the ``pd`` baseline on the test joints: the stiff
    servo's gains (docs/study.md). None = ``make_controller``'s Mbar Kp, Mbar Kd (0.54 N m/rad at
    the ankle: too soft, the robot fell in every run)."""
    model_torque_limit_nm: float | None = 2.5
    """Torque limit of every other joint [N m]: the robot's own (our DARWIN's: the MX-28's
    stall torque), recorded here; None when its joints' limits differ (they are kept)."""
    mbar_margin: float = 0.25
    """Relative margin below the stability limit for the model-derived M-bar."""
    mbar_sample_every_s: float = 0.025
    """Sampling period [s] of the one-step response along the runs it is derived from."""
    mbar_training_seeds: tuple[int, ...] = (1000, 1001, 1002)
    """Noise seeds of the runs under the disturbance (plan-following servo on every joint) whose
    states, with the nominal run's, M-bar is derived from (training seeds, never evaluation)."""
    reset_s_on_support_change: bool = False
    """Restart s at each planned support change (against double-support wind-up, docs/references.md
    R5)."""
    leak_hz: float = 0.0
    """Leak of s [Hz] of the TDC controllers (``TDC(leak_hz=...)``; 0 = the paper's integral)."""
    quick_duration_s: float | None = None
    """Simulated time of a ``--quick`` run [s]; None = the whole trajectory."""
    failure_max_error_rad: float = 1.0
    design: Mapping[str, float] | None = None
    """Correction parameters (fields of :class:`tdcflc.control.CorrectionDesign`) for this
    preset; None = ``DEFAULT_DESIGN``. Ignored for the families a ``design_file`` sets."""
    design_file: str | None = None
    """Name of the shipped design file (``tdcflc/data/designs/<name>.json``, written by
    ``tdcflc tune``) whose default designs the corrections use; None: ``design`` only."""
    features: PresetFeatures = field(default_factory=PresetFeatures)
    """What its runs compute and show beyond the metrics (CoP, key joints, figure runs)."""
    robot: RobotRef = field(default_factory=RobotRef)
    """The robot it is made for, and how its disturbance is scaled (not in :meth:`to_json`:
    results.json's ``robot`` records it)."""

    def setting(self, name: str) -> Setting:
        return setting_named(self, name)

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
            "servo_feedforward": self.servo_feedforward,
            "pd_baseline_gains": None
            if self.pd_gains is None
            else {"kp_nm_rad": self.pd_gains[0], "kd_nm_s_rad": self.pd_gains[1]},
            "model_torque_limit_nm": self.model_torque_limit_nm,
            "mbar_margin": self.mbar_margin,
            "mbar_sample_every_s": self.mbar_sample_every_s,
            "mbar_training_seeds": list(self.mbar_training_seeds),
            "reset_s_on_support_change": self.reset_s_on_support_change,
            "leak_hz": self.leak_hz,
            "quick_duration_s": self.quick_duration_s,
            "correction_design": None if self.design is None else dict(self.design),
            "design_file": self.design_file,
            "control_dt_s": 1e-3,
            "controllers": list(controller_names()),
        }

    def disturbances_for(self, setting: str) -> dict[str, JointDisturbance]:
        """Every test joint's disturbance under ``setting``."""
        st = self.setting(setting)
        return {j: st.disturbance(d) for j, d in self.disturbances.items()}


@dataclass(frozen=True, kw_only=True)
class LedPreset:
    """A led scenario's preset (:class:`LedScenario` in its features): what results.json and
    the report say of it; the app runs it through :mod:`tdcflc.tango`."""

    name: str
    description: str
    test_joints: tuple[str, ...]
    """Every joint runs the controller under test."""
    settings: tuple[Setting, ...]
    features: PresetFeatures
    robot: RobotRef = field(default_factory=RobotRef)

    def __post_init__(self) -> None:
        if self.features.led is None:
            raise ParameterError(f"led preset {self.name!r} needs features.led (a LedScenario)")

    def setting(self, name: str) -> Setting:
        return setting_named(self, name)

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "test_joints": list(self.test_joints),
            "settings": [s.to_json() for s in self.settings],
            "led": self.features.led.to_json(),
        }
