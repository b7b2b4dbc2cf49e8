"""Build any joint controller by name: the factory the simulation uses.

Names (``CONTROLLER_NAMES``):

- ``"pd"``: PD with Kp_nm = Mbar Kp [N m/rad] and Kd_nm = Mbar Kd [N m s/rad], i.e. the same
  stiffness and damping TDC injects, but without the time-delay estimate (and no feedforward).
  ``pd_gains=(Kp_nm, Kd_nm)`` replaces these with explicit gains (the sim's presets use the
  stiff servo's 20 N m/rad, 0.5 N m s/rad: Mbar-scaled gains are far too soft when Mbar is a
  small ankle inertia, see docs/sim.md).
- ``"tdc"``: plain TDC, eq. (9).
- ``"tdc-ivf"``: TDC + Gamma s (``LinearCorrection``).
- ``"tdc-tsm"``: TDC + K_t |s|^a sgn(s) (``TerminalSlidingCorrection``).
- ``"tdc-flc"``: TDC + K fuzzy(s) with the default rule base (``DEFAULT_RULES``, chosen by the
  measurement in benchmarks/ankle_1dof.py, see docs/control.md).
- ``"tdc-flc-paper"``: the same with the rule table exactly as printed in the paper.

The correction parameters come from a frozen :class:`CorrectionDesign`; ``DEFAULT_DESIGN`` holds
the values designed by the documented procedure of benchmarks/ankle_1dof.py (training seeds only).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tdcflc.control.base import check_count, check_scalar, joint_array
from tdcflc.control.corrections import (
    FuzzyCorrection,
    LinearCorrection,
    TerminalSlidingCorrection,
)
from tdcflc.control.pd import PD
from tdcflc.control.tdc import TDC, AccelEstimate
from tdcflc.errors import ParameterError, check_choice

CONTROLLER_NAMES: tuple[str, ...] = ("pd", "tdc", "tdc-ivf", "tdc-tsm", "tdc-flc", "tdc-flc-paper")

# Rule base of "tdc-flc": see docs/control.md for the measurement behind the choice.
DEFAULT_RULES = "sign-consistent"


@dataclass(frozen=True, kw_only=True)
class CorrectionDesign:
    """Parameters of the three corrections (scalars; the same for every joint).

    Attributes:
        ivf_gain: Gamma [1/s] of TDC-IVF.
        tsm_gain: K_t [(rad/s)^(1-a)/s] of TDC-TSM.
        tsm_power: a of TDC-TSM, 0 < a < 1.
        flc_gain: K of TDC-FLC (paper: 2).
        flc_s_scale: S_e [rad/s], |s| at which the FIS input err saturates.
        flc_ds_scale: S_de [rad/s], |s_k - s_{k-1}| at which derr saturates.
        flc_u_scale: S_u [rad/s^2], |fuzzy(s)| at saturated err.
    """

    # Designed by benchmarks/ankle_1dof.py (grid search, training seeds 1000-1003, 1-DOF ankle
    # M = 0.05 kg m^2, Mbar = 0.0375, the paper's disturbance; min RMS error with a torque total
    # variation <= 1.25 x plain TDC). See docs/control.md before using them on another plant.
    ivf_gain: float = 199.52623149688807  # 10**2.3, on the 31-point log grid 1-1000
    tsm_gain: float = 140.0
    tsm_power: float = 0.8
    flc_gain: float = 2.0  # the paper's K
    flc_s_scale: float = 2.0
    flc_ds_scale: float = 0.3
    flc_u_scale: float = 50.0

    def __post_init__(self) -> None:
        for name in ("ivf_gain", "tsm_gain", "flc_gain"):
            check_scalar(name, getattr(self, name), sign=">= 0")
        for name in ("tsm_power", "flc_s_scale", "flc_ds_scale", "flc_u_scale"):
            check_scalar(name, getattr(self, name))
        if self.tsm_power >= 1.0:
            raise ParameterError(f"tsm_power must be in (0, 1), got {self.tsm_power!r}")


DEFAULT_DESIGN = CorrectionDesign()


def make_correction(name: str, design: CorrectionDesign = DEFAULT_DESIGN):
    """The correction object of a controller name (None for "pd" and "tdc")."""
    check_choice("controller", name, CONTROLLER_NAMES)
    if name == "tdc-ivf":
        return LinearCorrection(design.ivf_gain)
    if name == "tdc-tsm":
        return TerminalSlidingCorrection(design.tsm_gain, design.tsm_power)
    if name in ("tdc-flc", "tdc-flc-paper"):
        from tdcflc.fuzzy import paper_fis

        rules = "paper" if name == "tdc-flc-paper" else DEFAULT_RULES
        return FuzzyCorrection(
            paper_fis(rules=rules),
            gain=design.flc_gain,
            s_scale=design.flc_s_scale,
            ds_scale=design.flc_ds_scale,
            u_scale=design.flc_u_scale,
        )
    return None


def make_controller(
    name: str,
    n: int,
    *,
    mbar,
    dt: float,
    kp=100.0,
    kd=20.0,
    torque_limit=None,
    accel: AccelEstimate = "velocity",
    accel_filter_hz: float | None = None,
    leak_hz: float = 0.0,
    design: CorrectionDesign = DEFAULT_DESIGN,
    pd_gains=None,
):
    """A controller of ``CONTROLLER_NAMES`` for n joints.

    Args:
        name: One of ``CONTROLLER_NAMES``.
        n: Number of joints.
        mbar: M-bar [kg m^2], scalar or (n,); for "pd" it scales the gains (see module doc)
            unless ``pd_gains`` is given.
        dt: Sample period [s].
        kp, kd: Injected error dynamics [1/s^2], [1/s] (paper: 100, 20).
        torque_limit: [N m], scalar or (n,), None = no limit.
        accel, accel_filter_hz, leak_hz: see :class:`TDC` (ignored by "pd").
        design: Correction parameters (default: the designed ``DEFAULT_DESIGN``).
        pd_gains: For "pd" only: (Kp_nm [N m/rad], Kd_nm [N m s/rad]), each scalar or (n,),
            used as they are instead of Mbar Kp, Mbar Kd (``mbar``, ``kp``, ``kd`` are then
            ignored). None (default): the Mbar-scaled gains. Ignored by the other controllers.
    """
    check_choice("controller", name, CONTROLLER_NAMES)
    n = check_count(n)
    if name == "pd":
        if pd_gains is not None:
            if not isinstance(pd_gains, tuple | list) or len(pd_gains) != 2:
                raise ParameterError(f"pd_gains must be (Kp_nm, Kd_nm), got {pd_gains!r}")
            kp_nm = joint_array("pd_gains[0] (Kp_nm)", pd_gains[0], n)
            kd_nm = joint_array("pd_gains[1] (Kd_nm)", pd_gains[1], n, allow_zero=True)
            return PD(kp_nm, kd_nm, torque_limit, n=n)
        mb = joint_array("mbar", mbar, n)
        kp_a = joint_array("kp", kp, n)
        kd_a = joint_array("kd", kd, n, allow_zero=True)
        return PD(np.asarray(mb * kp_a), np.asarray(mb * kd_a), torque_limit, n=n)
    return TDC(
        mbar,
        kp,
        kd,
        dt,
        correction=make_correction(name, design),
        accel=accel,
        accel_filter_hz=accel_filter_hz,
        torque_limit=torque_limit,
        leak_hz=leak_hz,
        n=n,
    )
