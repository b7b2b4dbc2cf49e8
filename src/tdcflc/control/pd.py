"""PD joint control, the model-free baseline without a time-delay estimate."""

from __future__ import annotations

import numpy as np

from tdcflc.control import _kernels as K
from tdcflc.control.base import GainController, shape_error


class PD(GainController):
    """tau = Kp e + Kd ed, clipped to ``torque_limit``.

    Args:
        kp: Proportional gain [N m/rad], scalar or per joint, > 0.
        kd: Derivative gain [N m s/rad], scalar or per joint, >= 0.
        n: Number of joints (inferred from array gains when omitted; 1 for scalars).
        torque_limit: Symmetric torque limit [N m] (scalar or per joint), None = no limit.

    ``torque`` returns an internal buffer (overwritten by the next call). ``s`` is always zero.
    """

    def __init__(self, kp, kd, torque_limit=None, *, n: int | None = None) -> None:
        super().__init__(kp, kd, torque_limit, n)

    def torque(self, q, qd, q_ref, qd_ref, qdd_ref, tau_applied=None) -> np.ndarray:
        try:
            ok = K.pd_step(q, qd, q_ref, qd_ref, self.kp, self.kd, self._lim, self._out)
        except Exception:  # numba typing error: not 1-D float arrays
            ok = False
        if not ok:
            raise shape_error(self.n, (q, qd, q_ref, qd_ref), ("q", "qd", "q_ref", "qd_ref"))
        return self._out
