"""TDC-PWL: the equal-capacity non-fuzzy baseline of the tuned FLC (issue 26; docs/control.md
"An equal-capacity baseline").

The same inputs as the FLC (err = s / S_e and derr = Δs / S_de, clipped to [-1, 1]), the same
free parameters, the same coordinates for the optimizer and the same sign constraint, but a
piecewise-linear surface instead of a fuzzy inference. The design's shape *is* an
:class:`~tdcflc.control.flc_design.FlcShape` (10 continuous numbers with S_e, S_de and the
centre slope; 18 three-level codes), read as a surface:

- knots of |err|: 0, c_s, c_m, c_b (constant beyond c_b, as the FLC's shoulders);
- knots of derr: -w_derr, 0, +w_derr (the N, ZE, P columns; constant beyond);
- three slope levels, l_0 = (w_z / c_s) l_1 <= l_1 = 2 o_1 < l_2 = 2 o_2 <= 1; the code of
  segment (row S, M or B) and column j picks the slope of |err| on that segment (code 0 the
  gentlest, as MED is the FLC's weakest output, code 2 the steepest, as VL / VH);
- node values V_0 = 0, V_i = V_{i-1} + l(code_i) (k_i - k_{i-1}) per side and column;
  h(err, derr) = sgn(err) x the bilinear interpolation of V (linear in |err| between knots,
  linear in derr between columns); the N rows use ``neg`` (NB, NM, NS x N, ZE, P), the P rows
  ``pos`` (PS, PM, PB x N, ZE, P), in the FLC's order.

The correction is c = K S_u h / w with w = (h(1, 0) - h(-1, 0)) / 2, so |c| reaches K S_u at
saturated err (derr = 0), as the FLC's. **Sign condition**: every slope level is > 0, so h has
the sign of err and s c(s, Δs) >= 0 for every member. **It contains the IVF**: with all 18
codes equal, h = l err on |err| <= c_b whatever derr, so c = K S_u s / (c_b S_e) = Gamma s
(tests/control/test_control_pwl.py: the same torques as TDC-IVF to 1e-12 in closed loop).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tdcflc.control import _kernels as K
from tdcflc.control.base import joint_array
from tdcflc.control.corrections import _BindOnce
from tdcflc.control.family import FamilySpaces, SearchSpace, quantiles
from tdcflc.control.flc_design import FlcShape, ShapedDesign
from tdcflc.errors import ParameterError


def slope_levels(shape: FlcShape) -> np.ndarray:
    """(l_0, l_1, l_2): the slopes of |err| the codes 0, 1, 2 pick (module doc)."""
    l1 = 2.0 * shape.o_1
    return np.array([shape.w_z / shape.c_s * l1, l1, 2.0 * shape.o_2])


def node_table(shape: FlcShape) -> tuple[np.ndarray, np.ndarray]:
    """(knots (4,), V (2, 3, 4)): the |err| knots and the node values V[side, column, knot]
    (side 0: err < 0 with ``neg``, 1: err >= 0 with ``pos``; column N, ZE, P)."""
    knots = np.array([0.0, shape.c_s, shape.c_m, shape.c_b])
    lv = slope_levels(shape)
    # segment rows from the centre outward: neg is NB, NM, NS; pos is PS, PM, PB
    neg = np.array(shape.neg).reshape(3, 3)[::-1]
    pos = np.array(shape.pos).reshape(3, 3)
    V = np.zeros((2, 3, 4))
    for side, codes in ((0, neg), (1, pos)):
        for j in range(3):
            for seg in range(3):
                V[side, j, seg + 1] = V[side, j, seg] + lv[codes[seg, j]] * (
                    knots[seg + 1] - knots[seg]
                )
    return knots, V


def half_span(shape: FlcShape) -> float:
    """w = (h(1, 0) - h(-1, 0)) / 2 > 0, the normalisation of the surface."""
    _, V = node_table(shape)
    return float(0.5 * (V[0, 1, 3] + V[1, 1, 3]))


def pwl_centre_slope(shape: FlcShape) -> float:
    """d(h / w)/d err at (0, 0): the mean of the two one-sided slopes (NS, ZE and PS, ZE)."""
    lv = slope_levels(shape)
    return float(0.5 * (lv[shape.neg[7]] + lv[shape.pos[1]]) / half_span(shape))


class PwlCorrection(_BindOnce):
    """c = K S_u h(s / S_e, Δs / S_de) / w (module doc) [rad/s^2].

    Args:
        shape: the :class:`FlcShape` read as a surface.
        gain: K (>= 0), s_scale: S_e [rad/s], ds_scale: S_de [rad/s], u_scale: S_u [rad/s^2]
            (> 0), each scalar or per joint.
    """

    def __init__(self, shape: FlcShape, gain=2.0, *, s_scale, ds_scale, u_scale) -> None:
        if not isinstance(shape, FlcShape):
            raise ParameterError(f"shape must be an FlcShape, got {type(shape).__name__}")
        self.shape = shape
        self._values = {"gain": gain, "s_scale": s_scale, "ds_scale": ds_scale, "u_scale": u_scale}
        for name, v in self._values.items():
            joint_array(name, v, np.size(v), allow_zero=name == "gain")
        self.knots, self.V = node_table(shape)
        self.w = half_span(shape)

    def bind(self, n: int, dt: float) -> None:
        v = self._values
        gain = joint_array("gain", v["gain"], n, allow_zero=True)
        s_scale = joint_array("s_scale", v["s_scale"], n)
        ds_scale = joint_array("ds_scale", v["ds_scale"], n)
        u_scale = joint_array("u_scale", v["u_scale"], n)
        self._claim(n)
        self._inv_se = 1.0 / s_scale
        self._inv_sde = 1.0 / ds_scale
        self._k_over_w = gain * u_scale / self.w

    def compute(self, s, ds, out) -> None:
        K.pwl_output(
            s, ds, self._inv_se, self._inv_sde, self._k_over_w, self.knots, self.V,
            self.shape.w_derr, out,
        )  # fmt: skip

    def __repr__(self) -> str:
        v = self._values
        return (
            f"PwlCorrection(gain={v['gain']!r}, s_scale={v['s_scale']!r}, "
            f"ds_scale={v['ds_scale']!r}, u_scale={v['u_scale']!r})"
        )


@dataclass(frozen=True, kw_only=True)
class PwlDesign(ShapedDesign):
    """TDC-PWL's design: a shape and the FLC's scales (the fields, checks and JSON of
    :class:`~tdcflc.control.flc_design.ShapedDesign`, as :class:`TunedFlc` has them): the
    shape read as a surface (module doc), S_u [rad/s^2] = |c| / K at saturated err, set from
    the surface's centre slope."""

    @staticmethod
    def _slope_of(shape: FlcShape) -> float:
        return pwl_centre_slope(shape)

    @property
    def centre_slope_per_s(self) -> float:
        """d c / d s at s = 0 [1/s] (the IVF gain with the same centre)."""
        return self.gain * self.u_scale_rad_s2 * pwl_centre_slope(self.shape) / self.s_scale_rad_s

    def correction(self) -> PwlCorrection:
        return PwlCorrection(
            self.shape,
            self.gain,
            s_scale=self.s_scale_rad_s,
            ds_scale=self.ds_scale_rad_s,
            u_scale=self.u_scale_rad_s2,
        )


LINEAR_CODES = (1,) * 9
"""All codes 1: the member that is an IVF (module doc); the starts of the search."""


def pwl_space(spaces: FamilySpaces) -> SearchSpace:
    """The FLC's 28 coordinates (:class:`~tdcflc.control.flc_space.FlcSpace`: the same box and
    names), read as a PWL design; the starts are linear members (an IVF each) spread along S_e
    and the slope as the FLC's are."""
    space = spaces.flc_space()
    b = space.bounds

    def from_vector(x) -> PwlDesign:
        flc = space.from_vector(x)  # the same checks and the same shape
        return PwlDesign.from_centre_slope(
            flc.shape,
            s_scale_rad_s=flc.s_scale_rad_s,
            ds_scale_rad_s=flc.ds_scale_rad_s,
            slope_per_s=10.0 ** float(np.clip(x[2], b[2, 0], b[2, 1])),
            gain=space.gain,
        )

    linear = FlcShape(neg=LINEAR_CODES, pos=LINEAR_CODES)

    def starts(k: int) -> np.ndarray:
        out = []
        for qi in quantiles(k):
            x = _vector(space, linear)
            x[0] = b[0, 0] + qi * (b[0, 1] - b[0, 0])
            x[1] = 0.5 * (b[1, 0] + b[1, 1])
            x[2] = b[2, 0] + qi * (b[2, 1] - b[2, 0])
            out.append(x)
        return np.array(out)

    return SearchSpace(
        tuple(n.replace("slope", "centre slope") for n in space.names), b, from_vector, starts
    )


def _vector(space, shape: FlcShape) -> np.ndarray:
    """The shape's coordinates (S_e, S_de, slope at 1, 1, 1: overwritten by the caller)."""
    from tdcflc.control.flc_design import TunedFlc

    x = space.to_vector(TunedFlc(shape=shape, gain=space.gain))
    x[:3] = [0.0, 0.0, math.log10(1.0)]
    return x
