"""The paper's study, declared once: which controllers are compared, the correction families
tuned whole, the comparisons made at matched chattering, the paper's joint and figure setting,
the hardware study's controllers, and each preset's features (:class:`~tdcflc.study.presets.
PresetFeatures`: CoP, key joints, figure runs).

Every part that needs one of these lists takes it from here (or from the controller registry,
:mod:`tdcflc.control.registry`, for what a controller is); :func:`declaration` writes the whole
of it into results.json (``study``), and the report reads it from there instead of retyping it.
"""

from __future__ import annotations

from tdcflc.control import controller_entry, controller_names, family_names

BASELINE = "tdc"
"""The controller every paired ratio is taken against (the paper's TDC)."""

PAPER_PRESET = "paper-ankle"
"""The preset of the paper's experiment (the paper comparison quotes its runs)."""

PAPER_JOINT_ROLE: tuple[str, str] = ("left", "ankle pitch")
"""The joint of the paper's experiment, by role: the left leg's ankle pitch (any robot)."""

PAPER_JOINT = "l_ankle_pitch"
"""The paper's joint on our DARWIN (:func:`paper_joint` gives it on any robot)."""


def paper_joint(robot=None) -> str:
    """The name of the paper's joint (:data:`PAPER_JOINT_ROLE`) on ``robot`` (a RobotRef, a
    name, a path or a Robot; None: our DARWIN)."""
    from tdcflc.study.robots import as_robot_ref

    side, role = PAPER_JOINT_ROLE
    return as_robot_ref(robot).load().leg_joint(side, role)


FIGURE_SETTING = "mbar-model"
"""The setting whose runs the figures show and the paper comparison quotes."""

COMPARISONS: tuple[tuple[str, str], ...] = (("tdc-flc", "tdc-ivf"), ("tdc-flc", "tdc-tsm"))
"""(a, b): family a against family b at matched torque TV on the held-out seeds."""

REPRODUCE_CONTROLLERS: tuple[str, ...] = (
    "pd",
    "tdc",
    "tdc-ivf",
    "tdc-tsm",
    "tdc-flc",
    "tdc-flc-paper",
)
"""The built-in controllers ``tdcflc reproduce``'s presets run (every registered controller
that is not ``benchmark_only``: :func:`tdcflc.control.controller_names`; a test keeps this
list and the presets' equal)."""


def benchmark_controllers() -> tuple[str, ...]:
    """The controllers of the benchmark comparison (issue 26): PD, TDC and every tuned family
    with the benchmark-only ones (``tdc-pwl``, ``tdc-asmc``, ``tdc-pntsm``), then the untuned
    benchmark entries (``tdc-flc-paper-scales``) and the printed table at tuned scales."""
    from tdcflc.control.registry import benchmark_names

    fams = family_names(benchmark=True)
    rest = [c for c in ("tdc-flc-paper", *benchmark_names()) if c not in fams]
    return ("pd", BASELINE, *fams, *rest)


BENCHMARK_COMPARISONS: tuple[tuple[str, str], ...] = (
    ("tdc-flc", "tdc-ivf"),
    ("tdc-flc", "tdc-tsm"),
    ("tdc-flc", "tdc-pwl"),
    ("tdc-flc", "tdc-asmc"),
    ("tdc-flc", "tdc-pntsm"),
)
"""(a, b) of the benchmark: the FLC against the linear corrections, the equal-capacity baseline
and the two literature variants (:mod:`tdcflc.study.uncertainty`)."""

BENCHMARK_LIMIT_SETTING = "mbar-model-limit6"
"""The paper-ankle setting of the benchmark's torque-limited comparison: the ankle limited to an
MX-64-class servo's 6 N m (the hardware study's ``mx64-like``), the designs carried over from the
unlimited benchmark (``tdcflc benchmark --carry-over``)."""


HARDWARE_CONTROLLERS: tuple[str, ...] = ("pd", "tdc", "tdc-ivf", "tdc-tsm", "tdc-flc")
"""The built-in controllers the hardware study runs (:func:`hardware_controllers` adds the
families registered later, plugins)."""


def hardware_controllers() -> tuple[str, ...]:
    """The controllers the hardware study runs through each servo-hardware model: PD, plain TDC
    and every tuned family, in registration order (a plugin family too)."""
    return ("pd", BASELINE, *family_names())


PLANT_VARIANT_CONTROLLERS: tuple[str, ...] = ("tdc", "tdc-ivf", "tdc-flc")
"""The controllers of the settings that vary the plant (noise sample time, friction model)."""


def mbar_controllers(names: tuple[str, ...] | None = None) -> tuple[str, ...]:
    """The controllers among ``names`` (default: every registered one) that use M-bar."""
    return tuple(c for c in (names or controller_names()) if controller_entry(c).uses_mbar)


def declaration(robot=None) -> dict:
    """The whole declaration as JSON (results.json ``study``; docs/results-format.md), its
    presets made for ``robot`` (None: our DARWIN)."""
    from tdcflc.study.families import family_names
    from tdcflc.study.presets import STUDY_PRESET_NAMES, get_preset

    presets = {name: get_preset(name, robot) for name in STUDY_PRESET_NAMES}
    return {
        "controllers": list(controller_names()),
        "display_names": {c: controller_entry(c).display_name for c in controller_names()},
        "mbar_controllers": list(mbar_controllers()),
        "families": list(family_names()),
        "comparisons": [list(c) for c in COMPARISONS],
        "baseline": BASELINE,
        "paper_preset": PAPER_PRESET,
        "paper_joint": paper_joint(robot),
        "figure_setting": FIGURE_SETTING,
        "hardware_controllers": list(hardware_controllers()),
        "plant_variant_controllers": list(PLANT_VARIANT_CONTROLLERS),
        "presets": {
            name: {
                "features": p.features.to_json(p),
                "settings": {s.name: list(s.controller_list()) for s in p.settings},
            }
            for name, p in presets.items()
        },
    }
