"""Compiled per-sample kernels of the controllers (numba, cached to ``__pycache__``).

Each kernel loops over the n joints and writes into preallocated arrays. It returns an int code
that the Python side turns into a clear error (:func:`tdcflc.control.base.call_error`): -1 when
an input array has the wrong length (numba does not check bounds), 1 + k n + i when entry i of
input k is NaN or infinite, checked before any state changes. The TDC kernels are a
transaction: :func:`tdc_pre` proposes the next state in ``nx``, the correction works on it, and
:func:`tdc_post` commits it only if all of it is finite, so a refused call leaves the controller
as it was. Row layout of the TDC state arrays is given by the ``ST_*`` constants.
"""

from __future__ import annotations

import math

from numba import njit

# Rows of the TDC state (the committed rows of S, see below).
ST_QD_PREV = 0  # qd_{k-1} [rad/s]
ST_Q_PREV = 1  # q_{k-1} [rad]
ST_Q_PREV2 = 2  # q_{k-2} [rad]
ST_ACC = 3  # filtered acceleration estimate qdd_{k-1} [rad/s^2]
ST_Z = 4  # integral part of s: -ed_0 + sum (Kd ed + Kp e) L [rad/s]
ST_S = 5  # s_k [rad/s]
ST_DS = 6  # s_k - s_{k-1} [rad/s]
ST_ED = 7  # ed_k [rad/s]
ST_TAU_OWN = 8  # own previous output, clipped to the limit [N m]
ST_CORR_TAU = 9  # torque added by the correction, Mbar * c [N m]
ST_BASE = 10  # TDE + injected error dynamics, eq. (9) [N m]
ST_CORR = 11  # correction c in the bracket of eq. (17) [rad/s^2]
ST_ROWS = 12

# The TDC's one state array S (shape (S_ROWS, n)): rows [0, ST_ROWS) are the state after the
# last accepted call, rows NX + r the state a call proposes, row S_OUT the returned torque.
# One array, so that a call unboxes as few arrays as before the transaction was added.
NX = ST_ROWS
S_OUT = 2 * ST_ROWS
S_ROWS = 2 * ST_ROWS + 1

# Rows of the TDC parameter array par (shape (PAR_ROWS, n)).
PAR_KP = 0
PAR_KD = 1
PAR_MBAR = 2
PAR_LIM = 3
PAR_ROWS = 4

# Entries of the TDC configuration array cfg.
CFG_DT = 0
CFG_BETA = 1  # low-pass factor of the acceleration estimate (1 = no filter)
CFG_LEAK = 2  # leak factor of s per sample (0 = no leak)
CFG_MODE = 3  # 0 = velocity difference, 1 = position second difference
CFG_FIRST = 4  # 1 until the first torque() call after reset
CFG_ROWS = 5

# Rows of the PD parameter array (shape (3, n)) and of its buffer (shape (2, n)).
PD_KP = 0
PD_KD = 1
PD_LIM = 2
PD_OUT = 0
PD_TMP = 1

N_INPUTS = 6  # q, qd, q_ref, qd_ref, qdd_ref, tau_applied


@njit(cache=True)
def _first_bad(a):  # pragma: no cover - compiled
    for i in range(a.shape[0]):
        if not math.isfinite(a[i]):
            return i
    return -1


@njit(cache=True)
def lengths_are(n, q, qd, q_ref, qd_ref, qdd_ref, tau):  # pragma: no cover - compiled
    """True if the six inputs all have length n (numba does not check bounds)."""
    return (
        q.shape[0] == n
        and qd.shape[0] == n
        and q_ref.shape[0] == n
        and qd_ref.shape[0] == n
        and qdd_ref.shape[0] == n
        and tau.shape[0] == n
    )


@njit(cache=True)
def first_nonfinite(q, qd, q_ref, qd_ref, qdd_ref, tau):  # pragma: no cover - compiled
    """0 if the six inputs (each of length n) are finite, else 1 + k n + i for the first
    non-finite entry (input k, joint i). Only called when a cheap check found a suspect."""
    n = q.shape[0]
    k = 0
    for a in (q, qd, q_ref, qd_ref, qdd_ref, tau):
        i = _first_bad(a)
        if i >= 0:
            return 1 + k * n + i
        k += 1
    return 0


@njit(cache=True)
def pd_step(q, qd, q_ref, qd_ref, qdd_ref, tau_applied, par, buf):  # pragma: no cover
    """tau = Kp e + Kd ed, clipped, into ``buf[PD_OUT]``, written only when every input and
    every torque is finite. Returns 0, -1 (a length is not n), 1 + k n + i (input k of q, qd,
    q_ref, qd_ref, qdd_ref, tau_applied is not finite at joint i) or 1 + 6 n + i (the torque
    at joint i would not be finite)."""
    n = buf.shape[1]
    if not lengths_are(n, q, qd, q_ref, qd_ref, qdd_ref, tau_applied):
        return -1
    bad = 0  # counts joints where some term is NaN or infinite (or a sum overflows)
    for i in range(n):
        t = par[PD_KP, i] * (q_ref[i] - q[i]) + par[PD_KD, i] * (qd_ref[i] - qd[i])
        bad += not math.isfinite(t + qdd_ref[i] + tau_applied[i])
        lim = par[PD_LIM, i]
        if t > lim:
            t = lim
        elif t < -lim:
            t = -lim
        buf[PD_TMP, i] = t
    if bad:  # a suspect: find it (a sum of large finite terms may be the only cause)
        code = first_nonfinite(q, qd, q_ref, qd_ref, qdd_ref, tau_applied)
        if code:
            return code
        for i in range(n):
            if not math.isfinite(buf[PD_TMP, i]):
                return 1 + N_INPUTS * n + i
    for i in range(n):
        buf[PD_OUT, i] = buf[PD_TMP, i]
    return 0


@njit(cache=True)
def tdc_pre(q, qd, q_ref, qd_ref, qdd_ref, tau_prev, par, cfg, S):  # pragma: no cover
    """TDE (eqs. 7-8), injected error dynamics (eq. 9) and the ISS s (eq. 14) for one sample.

    Reads the state rows of ``S`` and writes the proposed next state into rows NX + r; nothing
    of the state or ``cfg`` changes here (:func:`tdc_post` commits). Returns 0, -1 (a length is
    not n), 1 + k n + i (input k of q, qd, q_ref, qd_ref, qdd_ref, tau_prev is not finite at
    joint i) or 1 + 6 n + r n + i (finite inputs, but row r of the proposed state overflowed
    at joint i). Every input enters the proposed s or base torque, so one finiteness test of
    s + ds + base per joint finds any non-finite input (a NaN or inf never cancels to a finite
    number); the exact search runs only then.
    """
    n = S.shape[1]
    if not lengths_are(n, q, qd, q_ref, qd_ref, qdd_ref, tau_prev):
        return -1
    dt = cfg[CFG_DT]
    beta = cfg[CFG_BETA]
    leak = cfg[CFG_LEAK]
    pos_mode = cfg[CFG_MODE] != 0.0
    first = cfg[CFG_FIRST] != 0.0
    bad = 0
    for i in range(n):
        kp = par[PAR_KP, i]
        kd = par[PAR_KD, i]
        mbar = par[PAR_MBAR, i]
        e = q_ref[i] - q[i]
        ed = qd_ref[i] - qd[i]
        if pos_mode:
            acc = (q[i] - 2.0 * S[ST_Q_PREV, i] + S[ST_Q_PREV2, i]) / (dt * dt)
        else:
            acc = (qd[i] - S[ST_QD_PREV, i]) / dt  # mean acceleration over the last period
        S[NX + ST_Q_PREV2, i] = S[ST_Q_PREV, i]
        S[NX + ST_Q_PREV, i] = q[i]
        S[NX + ST_QD_PREV, i] = qd[i]
        acc_f = S[ST_ACC, i] + beta * (acc - S[ST_ACC, i])
        S[NX + ST_ACC, i] = acc_f
        z0 = -ed if first else S[ST_Z, i]  # at the first call s starts from ed - ed_0 = 0
        s_prev = S[ST_S, i]
        fb = kd * ed + kp * e
        z = z0 + dt * fb - leak * s_prev  # eq. (14), with an optional leak
        S[NX + ST_Z, i] = z
        s = ed + z
        ds = s - s_prev
        S[NX + ST_DS, i] = ds
        S[NX + ST_S, i] = s
        S[NX + ST_ED, i] = ed
        # eq. (9): tau_{k-1} - Mbar qdd_{k-1} + Mbar (qdd_d + Kd ed + Kp e)
        base = tau_prev[i] - mbar * acc_f + mbar * (qdd_ref[i] + fb)
        S[NX + ST_BASE, i] = base
        bad += not math.isfinite(s + ds + base)  # a NaN or inf anywhere shows here
    if bad:  # a non-finite input, or an overflow (or a sum of large finite terms): find it
        code = first_nonfinite(q, qd, q_ref, qd_ref, qdd_ref, tau_prev)
        if code:
            return code
        for r in range(ST_ROWS):
            if r != ST_CORR and r != ST_CORR_TAU and r != ST_TAU_OWN:
                for i in range(n):
                    if not math.isfinite(S[NX + r, i]):
                        return 1 + N_INPUTS * n + r * n + i
    return 0


@njit(cache=True)
def tdc_post(par, cfg, S):  # pragma: no cover - compiled
    """Add Mbar * c (eq. 17), clip to the limit, keep the clipped output for the next TDE.

    Commits the proposed rows into the state and writes the output row only when the
    correction and the torque are finite for every joint; else returns 1 + 6 n + r n + i (row
    r of the state, joint i; the codes of :func:`tdc_pre`) and changes nothing.
    """
    n = S.shape[1]
    bad = 0
    for i in range(n):
        ct = par[PAR_MBAR, i] * S[NX + ST_CORR, i]
        S[NX + ST_CORR_TAU, i] = ct
        t = S[NX + ST_BASE, i] + ct
        lim = par[PAR_LIM, i]
        if t > lim:
            t = lim
        elif t < -lim:
            t = -lim
        S[NX + ST_TAU_OWN, i] = t
        bad += not math.isfinite(ct + t)
    if bad:
        for r in (ST_CORR, ST_CORR_TAU, ST_TAU_OWN):  # tdc_pre checked the other rows
            for i in range(n):
                if not math.isfinite(S[NX + r, i]):
                    return 1 + N_INPUTS * n + r * n + i
    for r in range(ST_ROWS):
        for i in range(n):
            S[r, i] = S[NX + r, i]
    for i in range(n):
        S[S_OUT, i] = S[ST_TAU_OWN, i]
    cfg[CFG_FIRST] = 0.0
    return 0


@njit(cache=True)
def fuzzy_inputs(s, ds, inv_se, inv_sde, x):  # pragma: no cover - compiled
    """Scaled FIS inputs: err = s / S_e, derr = ds / S_de (the evaluator clips to [-1, 1])."""
    for i in range(s.shape[0]):
        x[i, 0] = s[i] * inv_se[i]
        x[i, 1] = ds[i] * inv_sde[i]


@njit(cache=True)
def fuzzy_output(y, y0, k_over_w, out):  # pragma: no cover - compiled
    """c = K fuzzy(s), fuzzy = -S_u (y - y0) / w (docs/references.md R6 sign mapping), eq. (16)."""
    for i in range(y.shape[0]):
        out[i] = -k_over_w[i] * (y[i] - y0)


@njit(cache=True)
def tsm_output(s, gain, power, out):  # pragma: no cover - compiled
    """c = K_t |s|^a sgn(s), 0 < a < 1."""
    for i in range(s.shape[0]):
        v = s[i]
        if v > 0.0:
            out[i] = gain[i] * math.pow(v, power[i])
        elif v < 0.0:
            out[i] = -gain[i] * math.pow(-v, power[i])
        else:
            out[i] = 0.0


@njit(cache=True)
def pwl_output(s, ds, inv_se, inv_sde, k_over_w, knots, V, w_d, out):  # pragma: no cover
    """TDC-PWL's c = K S_u h(s / S_e, ds / S_de) / w (:mod:`tdcflc.control.pwl`): ``knots``
    (4,) of |err|, ``V`` (2, 3, 4) the node values, ``w_d`` the derr half width."""
    for i in range(s.shape[0]):
        e = s[i] * inv_se[i]
        e = min(max(e, -1.0), 1.0)
        d = ds[i] * inv_sde[i]
        d = min(max(d, -w_d), w_d)
        side = 1 if e >= 0.0 else 0
        a = abs(e)
        m = 3
        while m > 0 and a < knots[m]:
            m -= 1
        # a in [knots[m], knots[m + 1]) (m = 3: beyond the last knot, constant)
        vals0 = 0.0
        vals1 = 0.0
        vals2 = 0.0
        if m == 3:
            vals0, vals1, vals2 = V[side, 0, 3], V[side, 1, 3], V[side, 2, 3]
        else:
            t = (a - knots[m]) / (knots[m + 1] - knots[m])
            vals0 = V[side, 0, m] + t * (V[side, 0, m + 1] - V[side, 0, m])
            vals1 = V[side, 1, m] + t * (V[side, 1, m + 1] - V[side, 1, m])
            vals2 = V[side, 2, m] + t * (V[side, 2, m + 1] - V[side, 2, m])
        u = d / w_d
        if u < 0.0:
            v = vals1 + (-u) * (vals0 - vals1)
        else:
            v = vals1 + u * (vals2 - vals1)
        out[i] = k_over_w[i] * v if e >= 0.0 else -k_over_w[i] * v


@njit(cache=True)
def asmc_output(s, gain, kmin, eps, alpha, dt, out, nxt):  # pragma: no cover - compiled
    """TDC-ASMC's c = K_k sgn(s) into ``out`` and the proposed K_{k+1} into ``nxt``
    (:class:`tdcflc.control.variants.AsmcCorrection`; committed only for an accepted call)."""
    for i in range(s.shape[0]):
        a = abs(s[i])
        out[i] = gain[i] * (1.0 if s[i] > 0.0 else (-1.0 if s[i] < 0.0 else 0.0))
        if a > eps[i]:
            nxt[i] = gain[i] + dt * alpha[i] * a
        else:
            k = gain[i] - dt * alpha[i] * eps[i] * eps[i] / max(a, 1e-3 * eps[i])
            nxt[i] = max(kmin[i], k)
        if not math.isfinite(a):  # a refused call: out is not finite, TDC refuses it
            nxt[i] = gain[i]


@njit(cache=True)
def pntsm_output(e, ed, gamma, p, k1, k2, rho, kp, kd, out):  # pragma: no cover - compiled
    """TDC-PNTSM's c = u - (K_d ed + K_p e) (:class:`tdcflc.control.variants.PntsmCorrection`)."""
    for i in range(e.shape[0]):
        x = ed[i]
        sx = 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)
        ax = abs(x)
        sigma = e[i] + gamma[i] * sx * ax**p
        ss = 1.0 if sigma > 0.0 else (-1.0 if sigma < 0.0 else 0.0)
        u = sx * ax ** (2.0 - p) / (gamma[i] * p) + k1[i] * sigma + k2[i] * ss * abs(sigma) ** rho
        out[i] = u - (kd[i] * x + kp[i] * e[i])
