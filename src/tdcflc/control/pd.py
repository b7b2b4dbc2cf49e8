"""PD joint control, the model-free baseline without a time-delay estimate."""

from __future__ import annotations

import numpy as np

from tdcflc.control import _kernels as K
from tdcflc.control.base import check_count, joint_array, limit_array, shape_error, state_array


class PD:
    """tau = Kp e + Kd ed, clipped to ``torque_limit``.

    Args:
        kp: Proportional gain [N m/rad], scalar or per joint, > 0.
        kd: Derivative gain [N m s/rad], scalar or per joint, >= 0.
        n: Number of joints (inferred from array gains when omitted; 1 for scalars).
        torque_limit: Symmetric torque limit [N m] (scalar or per joint), None = no limit.

    ``torque`` returns an internal buffer (overwritten by the next call). ``s`` is always zero.
    """

    def __init__(self, kp, kd, torque_limit=None, *, n: int | None = None) -> None:
        n = _infer_n(n, kp, kd, torque_limit)
        self.n = n
        self.kp = joint_array("kp", kp, n)
        self.kd = joint_array("kd", kd, n, allow_zero=True)
        self.torque_limit = torque_limit
        self._lim = limit_array(torque_limit, n)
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
        try:
            ok = K.pd_step(q, qd, q_ref, qd_ref, self.kp, self.kd, self._lim, self._out)
        except Exception:  # numba typing error: not 1-D float arrays
            ok = False
        if not ok:
            raise shape_error(self.n, (q, qd, q_ref, qd_ref), ("q", "qd", "q_ref", "qd_ref"))
        return self._out


def _infer_n(n, *values) -> int:
    """The joint count: ``n`` if given, else the length of the first array-valued parameter."""
    if n is not None:
        return check_count(n)
    for v in values:
        if v is not None and np.ndim(v) == 1:
            return check_count(len(v))
    return 1
