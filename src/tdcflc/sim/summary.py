"""The summary log of a run (``SimOptions.log="summary"``): the per-joint metrics as running sums.

:func:`accumulate` adds logged ticks (of the whole run's logs or of the summary log's window)
to per-joint compensated (Kahan)
sums: the squared error ``e = q_ref - q``, the largest ``|e|``, the squared applied torque and
``|tau_k - tau_{k-1}|``; :func:`summary_metrics` turns them into the six metrics of
:func:`tdcflc.metrics.joint_metrics` without a pass over the logs. The loop adds each call's
ticks as it goes (:meth:`tdcflc.sim.loop.ClosedLoop.advance`; a failing tick's torque is set
after the tick, so the rows are added once final). The sums are compensated, so they differ from
numpy's pairwise sums of the full log by rounding only (<= 1e-12 relative, tested against the
full log's metrics); the maximum is exact.
"""

from __future__ import annotations

import math

import numba
import numpy as np

SUM_ROWS = 8  # e^2 (sum, comp.), max |e|, tau^2 (sum, comp.), |d tau| (sum, comp.), last tau


@numba.njit(cache=True)
def _kahan(S, row, i, v):  # pragma: no cover - compiled
    y = v - S[row + 1, i]
    t = S[row, i] + y
    S[row + 1, i] = (t - S[row, i]) - y
    S[row, i] = t


@numba.njit(cache=True)
def accumulate(r0, r1, k0, qr, L, S):  # pragma: no cover - compiled
    """Add the log rows r0 .. r1 - 1, global ticks k0 .. (``qr`` (T, n) the reference, ``L``
    the loop's (6, rows, n) logs, the whole run's or a window of them: q row 0, applied torque
    row 3) to the sums ``S`` (SUM_ROWS, n); the last torque added is kept in ``S[7]`` for the
    next row's |tau_k - tau_{k-1}|."""
    n = S.shape[1]
    for r in range(r0, r1):
        k = k0 + (r - r0)
        for i in range(n):
            e = qr[k, i] - L[0, r, i]
            _kahan(S, 0, i, e * e)
            a = abs(e)
            if a > S[2, i] or a != a:  # a NaN error makes the maximum NaN, as np.max does
                S[2, i] = a
            t = L[3, r, i]
            _kahan(S, 3, i, t * t)
            if k > 0:
                _kahan(S, 5, i, abs(t - S[7, i]))
            S[7, i] = t


def new_sums(n: int) -> np.ndarray:
    """Empty sums for ``n`` joints."""
    S = np.zeros((SUM_ROWS, n))
    S[2] = -np.inf
    return S


def summary_metrics(S: np.ndarray, n_ticks: int, names) -> dict[str, dict[str, float]]:
    """``{joint: {metric: value}}`` (the names of :data:`tdcflc.metrics.METRIC_NAMES`) from the
    sums of ``n_ticks`` ticks."""
    out = {}
    for i, j in enumerate(names):
        if n_ticks:
            r = math.sqrt(S[0, i] / n_ticks)
            m = float(S[2, i])
            rt = math.sqrt(S[3, i] / n_ticks)
        else:
            r = m = rt = math.nan
        out[j] = {
            "rms_error_rad": r,
            "rms_error_deg": math.degrees(r),
            "max_error_rad": m,
            "max_error_deg": math.degrees(m),
            "rms_torque_nm": rt,
            "torque_tv_nm": float(S[5, i]) if n_ticks > 1 else 0.0,
        }
    return out


def servo_rms(S: np.ndarray, n_ticks: int, columns) -> np.ndarray | None:
    """RMS errors [rad] of the joints ``columns`` from the sums of ``n_ticks`` ticks (the
    servo-held joints' figure of the plant health); None without joints or ticks."""
    cols = list(columns)
    if not cols or not n_ticks:
        return None
    return np.sqrt(S[0, cols] / n_ticks)
