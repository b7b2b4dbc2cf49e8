"""TDC variants of the literature, as benchmark entries (issue 26; docs/control.md "TDC variants
of the literature", docs/equations.md):

- **TDC-ASMC** (:class:`AsmcCorrection`), *after* Baek, Jin, Han (IEEE TIE 2016, R32): TDE with
  an adaptive sliding-mode switching gain on TDC's ISS s, c = K_k sgn(s), where K grows with |s|
  while |s| exceeds a bound eps and shrinks, at a rate inversely proportional to |s|, inside it:

      K_{k+1} = K_k + L alpha |s_k|                         if |s_k| > eps
      K_{k+1} = max(K_min, K_k - L alpha eps^2 / |s_k|)      otherwise (|s_k| >= eps / 1000)

  Its design: the gain floor as a slope, K_min = slope eps (slope on the shared gain axis), eps
  and alpha. The adaptive gain is state: it advances only when TDC accepts the call
  (:class:`VariantTDC` calls ``commit``), and ``reset`` restarts it at K_min.
- **TDC-PNTSM** (:class:`PntsmCorrection`), *after* Jin, Lee, Chang, Choi (IEEE TIE 2009, R33):
  TDE with a nonsingular terminal sliding manifold on the joint error e = q_d - q,
  sigma = e + gamma sig(ed)^p (1 < p < 2, sig(x)^p = |x|^p sgn(x)), and the acceleration
  u = qdd_d + sig(ed)^(2-p) / (gamma p) + K_1 sigma + K_2 sig(sigma)^rho (0 < rho < 1), i.e.
  tau = N_k + Mbar u. With exact TDE the error obeys
  e'' = -sig(e')^(2-p) / (gamma p) - K_1 sigma - K_2 sig(sigma)^rho, so sigma' = -gamma p
  |e'|^(p-1) (K_1 sigma + K_2 sig(sigma)^rho). In TDC's bracket it is the correction
  c = u - qdd_d - (K_d ed + K_p e), which needs e and ed: :class:`VariantTDC` hands them over.
- **TDC-FLC-PAPER-SCALES**: the printed rule table at the paper's own scales (the FIS's
  universes in rad/s and rad/s^2: S_e = S_de = 1 rad/s, the output's offset y - y(0, 0) taken
  as rad/s^2, K = 2), beside ``tdc-flc-paper``, which runs the printed rules at the tuned
  FLC's scales.

The full texts of R32 and R33 were not reachable here; the laws are the standard forms their
abstracts and the TDE-NTSM literature state, and the entries are named "after" the papers.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tdcflc.control import _kernels as K
from tdcflc.control.base import check_scalar, joint_array
from tdcflc.control.corrections import _BindOnce
from tdcflc.control.family import FamilySpaces, SearchSpace, gain_starts, log_axis, strict_from_json
from tdcflc.control.tdc import TDC
from tdcflc.errors import ParameterError


class VariantTDC(TDC):
    """TDC whose correction may keep state or read the joint errors: before the correction it
    writes e = q_d - q into the correction's ``errors`` buffer (when it has one; ed is the
    proposed row of TDC's state), and after an accepted call it calls ``commit()`` (when it has
    one); ``reset`` calls the correction's ``reset_state()``. A refused call changes nothing."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        c = self.correction
        self._commit = getattr(c, "commit", None)
        self._errors = getattr(c, "errors", None)
        if self._errors is not None:
            c.attach(self._S[K.NX + K.ST_ED], self.kp, self.kd)

    def reset(self, q, qd, tau=None) -> None:
        super().reset(q, qd, tau)
        reset_state = getattr(self.correction, "reset_state", None)
        if reset_state is not None:
            reset_state()

    def torque(self, q, qd, q_ref, qd_ref, qdd_ref, tau_applied=None) -> np.ndarray:
        if self._errors is not None:
            try:
                with np.errstate(all="ignore"):  # an overflow is refused by TDC's checks
                    np.subtract(q_ref, q, out=self._errors)
            except (TypeError, ValueError):  # a wrong call: TDC's own checks name it
                pass
        out = super().torque(q, qd, q_ref, qd_ref, qdd_ref, tau_applied)
        if self._commit is not None:
            self._commit()
        return out


class AsmcCorrection(_BindOnce):
    """c = K_k sgn(s) with the adaptive gain of the module doc (after R32).

    Args:
        gain_min_rad_s2: K_min [rad/s^2], >= 0, the floor and the start of K.
        bound_rad_s: eps [rad/s], > 0.
        adapt_rate_per_s2: alpha [1/s^2], > 0.
    """

    def __init__(self, gain_min_rad_s2, bound_rad_s, adapt_rate_per_s2) -> None:
        self._v = (gain_min_rad_s2, bound_rad_s, adapt_rate_per_s2)
        joint_array("gain_min_rad_s2", gain_min_rad_s2, np.size(gain_min_rad_s2), allow_zero=True)
        joint_array("bound_rad_s", bound_rad_s, np.size(bound_rad_s))
        joint_array("adapt_rate_per_s2", adapt_rate_per_s2, np.size(adapt_rate_per_s2))

    def bind(self, n: int, dt: float) -> None:
        kmin = joint_array("gain_min_rad_s2", self._v[0], n, allow_zero=True)
        eps = joint_array("bound_rad_s", self._v[1], n)
        alpha = joint_array("adapt_rate_per_s2", self._v[2], n)
        self._claim(n)
        self.dt, self.kmin, self.eps, self.alpha = dt, kmin, eps, alpha
        self.gain = kmin.copy()  # K_k, the committed state
        self._next = kmin.copy()  # K_{k+1} proposed by the last compute

    def reset_state(self) -> None:
        self.gain[:] = self.kmin
        self._next[:] = self.kmin

    def compute(self, s, ds, out) -> None:
        K.asmc_output(s, self.gain, self.kmin, self.eps, self.alpha, self.dt, out, self._next)

    def commit(self) -> None:
        self.gain[:] = self._next


@dataclass(frozen=True, kw_only=True)
class AsmcDesign:
    """TDC-ASMC's design.

    Attributes:
        slope_per_s: K_min / eps [1/s], > 0: the gain floor as the slope of the secant at eps.
        bound_rad_s: eps [rad/s], > 0.
        adapt_rate_per_s2: alpha [1/s^2], > 0.
    """

    slope_per_s: float = 100.0
    bound_rad_s: float = 0.01
    adapt_rate_per_s2: float = 1.0e4

    def __post_init__(self) -> None:
        for name in ("slope_per_s", "bound_rad_s", "adapt_rate_per_s2"):
            check_scalar(name, getattr(self, name))

    def to_json(self) -> dict:
        return {
            "slope_per_s": self.slope_per_s,
            "bound_rad_s": self.bound_rad_s,
            "adapt_rate_per_s2": self.adapt_rate_per_s2,
        }

    @classmethod
    def from_json(cls, d: Mapping) -> AsmcDesign:
        return strict_from_json(cls, d)

    def correction(self) -> AsmcCorrection:
        return AsmcCorrection(
            self.slope_per_s * self.bound_rad_s, self.bound_rad_s, self.adapt_rate_per_s2
        )


ASMC_BOUND_RAD_S = (1e-4, 1.0)
ASMC_RATE_PER_S2 = (1.0, 1e7)


def asmc_space(spaces: FamilySpaces) -> SearchSpace:
    """log10 slope on the shared gain range, log10 eps, log10 alpha."""
    b = np.array(
        [log_axis(*spaces.gain_per_s), log_axis(*ASMC_BOUND_RAD_S), log_axis(*ASMC_RATE_PER_S2)]
    )

    def from_vector(x) -> AsmcDesign:
        return AsmcDesign(
            slope_per_s=10.0 ** float(x[0]),
            bound_rad_s=10.0 ** float(x[1]),
            adapt_rate_per_s2=10.0 ** float(x[2]),
        )

    return SearchSpace(
        ("log10 K_min/eps [1/s]", "log10 eps [rad/s]", "log10 alpha [1/s^2]"),
        b,
        from_vector,
        lambda k: gain_starts(b, k),
    )


class PntsmCorrection(_BindOnce):
    """The PNTSM acceleration of the module doc (after R33) as TDC's correction
    c = sig(ed)^(2-p) / (gamma p) + K_1 sigma + K_2 sig(sigma)^rho - (K_d ed + K_p e).

    Args:
        gamma: gamma [s^p rad^(1-p)], > 0; power: p, 1 < p < 2; k1_per_s2: K_1 [1/s^2] >= 0;
        k2: K_2 [rad^(1-rho)/s^2] >= 0; rho: 0 < rho < 1.
    """

    def __init__(self, gamma, power, k1_per_s2, k2, rho) -> None:
        self._v = (gamma, power, k1_per_s2, k2, rho)
        if not 1.0 < float(power) < 2.0:
            raise ParameterError(f"power (p) must be in (1, 2), got {power!r}")
        if not 0.0 < float(rho) < 1.0:
            raise ParameterError(f"rho must be in (0, 1), got {rho!r}")
        self.errors: np.ndarray | None = None

    def bind(self, n: int, dt: float) -> None:
        g, p, k1, k2, rho = self._v
        self.gamma = joint_array("gamma", g, n)
        self.power = float(p)
        self.k1 = joint_array("k1_per_s2", k1, n, allow_zero=True)
        self.k2 = joint_array("k2", k2, n, allow_zero=True)
        self.rho = float(rho)
        self._claim(n)
        self.errors = np.zeros(n)
        self._ed = None

    def attach(self, ed_row: np.ndarray, kp: np.ndarray, kd: np.ndarray) -> None:
        """The proposed ed row of TDC's state and its gains (:class:`VariantTDC`)."""
        self._ed, self._kp, self._kd = ed_row, kp, kd

    def compute(self, s, ds, out) -> None:
        if self._ed is None:
            raise ParameterError("a PntsmCorrection needs VariantTDC (it reads e and ed)")
        K.pntsm_output(self.errors, self._ed, self.gamma, self.power, self.k1, self.k2, self.rho,
               self._kp, self._kd, out)  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class PntsmDesign:
    """TDC-PNTSM's design (module doc).

    Attributes:
        k1_per_s2: K_1 [1/s^2] (the linear reaching gain; the shared gain axis carries
            sqrt(K_1) [1/s]); gamma: gamma; power: p in (1, 2); k2: K_2; rho: in (0, 1).
    """

    k1_per_s2: float = 100.0
    gamma: float = 0.05
    power: float = 1.5
    k2: float = 1.0
    rho: float = 0.5

    def __post_init__(self) -> None:
        check_scalar("k1_per_s2", self.k1_per_s2, sign=">= 0")
        check_scalar("gamma", self.gamma)
        check_scalar("k2", self.k2, sign=">= 0")
        if not 1.0 < self.power < 2.0:
            raise ParameterError(f"power must be in (1, 2), got {self.power!r}")
        if not 0.0 < self.rho < 1.0:
            raise ParameterError(f"rho must be in (0, 1), got {self.rho!r}")

    def to_json(self) -> dict:
        return {
            "k1_per_s2": self.k1_per_s2,
            "gamma": self.gamma,
            "power": self.power,
            "k2": self.k2,
            "rho": self.rho,
        }

    @classmethod
    def from_json(cls, d: Mapping) -> PntsmDesign:
        return strict_from_json(cls, d)

    def correction(self) -> PntsmCorrection:
        return PntsmCorrection(self.gamma, self.power, self.k1_per_s2, self.k2, self.rho)


PNTSM_GAMMA = (1e-4, 1.0)
PNTSM_POWER_MINUS_1 = (0.05, 0.95)
PNTSM_K2 = (1e-3, 1e4)
PNTSM_RHO = (0.1, 0.9)


def pntsm_space(spaces: FamilySpaces) -> SearchSpace:
    """log10 sqrt(K_1) on the shared gain range, log10 gamma, p - 1, log10 K_2, rho."""
    b = np.array(
        [
            log_axis(*spaces.gain_per_s),
            log_axis(*PNTSM_GAMMA),
            PNTSM_POWER_MINUS_1,
            log_axis(*PNTSM_K2),
            PNTSM_RHO,
        ]
    )

    def from_vector(x) -> PntsmDesign:
        return PntsmDesign(
            k1_per_s2=(10.0 ** float(x[0])) ** 2,
            gamma=10.0 ** float(x[1]),
            power=1.0 + float(x[2]),
            k2=10.0 ** float(x[3]),
            rho=float(x[4]),
        )

    return SearchSpace(
        ("log10 sqrt(K_1) [1/s]", "log10 gamma", "p - 1", "log10 K_2", "rho"),
        b,
        from_vector,
        lambda k: gain_starts(b, k),
    )


@functools.lru_cache(maxsize=1)
def paper_own_scales():
    """The printed FIS's scales in the paper's own units (module doc): K = 2, S_e = S_de = 1
    rad/s and S_u = w of the printed table, so that fuzzy = -(y - y(0, 0)) [rad/s^2]."""
    from tdcflc.control.builtin_families import FlcScales
    from tdcflc.control.corrections import FuzzyCorrection
    from tdcflc.fuzzy import paper_fis

    w = FuzzyCorrection(paper_fis(rules="paper"), 2.0, s_scale=1.0, ds_scale=1.0, u_scale=1.0).w
    if not (math.isfinite(w) and w > 0.0):  # pragma: no cover - the FIS is fixed
        raise ParameterError(f"the printed FIS's half span must be > 0, got {w!r}")
    return FlcScales(gain=2.0, s_scale_rad_s=1.0, ds_scale_rad_s=1.0, u_scale_rad_s2=w)
