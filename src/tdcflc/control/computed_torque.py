"""Computed-torque control: the model-based reference (needs M(q) and the bias forces)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from tdcflc.control.base import joint_array, limit_array, shape_error, state_array
from tdcflc.control.pd import _infer_n
from tdcflc.errors import ParameterError

Dynamics = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


class ComputedTorque:
    """tau = M(q) (qdd_d + Kd ed + Kp e) + b(q, qd), clipped to ``torque_limit``.

    Args:
        kp: Proportional gain [1/s^2], scalar or per joint, > 0.
        kd: Derivative gain [1/s], scalar or per joint, >= 0.
        dynamics: ``dynamics(q, qd) -> (M, bias)``: the (n, n) mass matrix [kg m^2] and the
            (n,) bias torques [N m] (Coriolis, centrifugal, gravity, springs). With MuJoCo these
            are ``mj_fullM`` and ``qfrc_bias`` (plus passive forces) of the controlled joints.
        n: Number of joints (inferred from array gains when omitted; 1 for scalars).
        torque_limit: Symmetric torque limit [N m], None = no limit.

    It calls ``dynamics`` every sample; its cost is the model's. ``torque`` returns an internal
    buffer. ``s`` is always zero.
    """

    def __init__(
        self, kp, kd, dynamics: Dynamics, torque_limit=None, *, n: int | None = None
    ) -> None:
        if not callable(dynamics):
            raise ParameterError(
                f"dynamics must be a callable (q, qd) -> (M, bias), got {type(dynamics).__name__}"
            )
        n = _infer_n(n, kp, kd, torque_limit)
        self.n = n
        self.kp = joint_array("kp", kp, n)
        self.kd = joint_array("kd", kd, n, allow_zero=True)
        self.dynamics = dynamics
        self.torque_limit = torque_limit
        self._lim = limit_array(torque_limit, n)
        self._u = np.zeros(n)
        self._v = np.zeros(n)
        self._out = np.zeros(n)
        self._s = np.zeros(n)
        self.last_correction = np.zeros(n)

    @property
    def s(self) -> np.ndarray:
        return self._s

    def reset(self, q, qd, tau=None) -> None:
        state_array("q", q, self.n)
        state_array("qd", qd, self.n)
        self._out[:] = state_array("tau", tau, self.n)

    def torque(self, q, qd, q_ref, qd_ref, qdd_ref, tau_applied=None) -> np.ndarray:
        n = self.n
        arrays = (q, qd, q_ref, qd_ref, qdd_ref)
        if any(np.shape(a) != (n,) for a in arrays):
            raise shape_error(n, arrays, ("q", "qd", "q_ref", "qd_ref", "qdd_ref"))
        mass, bias = self.dynamics(q, qd)
        u, v = self._u, self._v
        np.subtract(q_ref, q, out=u)
        u *= self.kp
        u += qdd_ref
        np.subtract(qd_ref, qd, out=v)
        v *= self.kd
        u += v
        np.matmul(mass, u, out=self._out)
        self._out += bias
        np.clip(self._out, -self._lim, self._lim, out=self._out)
        return self._out
