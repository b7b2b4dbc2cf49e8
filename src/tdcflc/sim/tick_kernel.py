"""One control tick of the closed loop in one compiled call (numba, cached).

:func:`tick` does everything of a tick except ``mj_step``: it reads the state after the last
step (the sticking friction's constraint torque, q, qd and the applied torque, the contacts),
restarts s at a contact change, runs every group's controller (TDC with no, the linear, the
terminal-sliding, the fuzzy or the piecewise-linear correction; the benchmark's VariantTDC with
one of these, the adaptive sliding-mode or the PNTSM correction; PD; the servo), adds the
feed-forward torque, logs s and the correction, and then does what
:func:`tdcflc.sim.kernels.pre_step` does (logs, checks, disturbances, ``ctrl`` and
``qfrc_applied``). It calls the same compiled functions as the
Python path (``tdcflc.control._kernels.tdc_pre``, ``tdc_post``, ``pd_step``, the fuzzy
engine's kernel, :func:`tdcflc.sim.kernels.post_step`, ``pre_step``), so a run is the same to
the bit.

Its arguments are three tables (numba type-checks and unboxes every argument of every call,
about 85 ns each): ``A`` holds the addresses of every array it reads or writes (MuJoCo's
``mjData`` fields, the run's buffers and logs, each controller's own state and parameters),
``D`` the sizes, offsets and codes, ``F`` the scalar parameters; the arrays are built as
zero-copy views from the addresses inside the call (``_f1`` ...). The tables are laid out by
:mod:`tdcflc.sim.tick` (which keeps every array alive for as long as the tables are used).

The module's cache depends on the files of the functions it calls (``tdcflc.sim._njit_cache``).
"""

from __future__ import annotations

import os

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

import tdcflc.control._kernels as CK
import tdcflc.fuzzy.kernel as FK
import tdcflc.sim.kernels as SK
from tdcflc.sim._njit_cache import cache_with_dependencies

_CACHE = cache_with_dependencies(__file__, [CK.__file__, FK.__file__, SK.__file__])

# ---- A: addresses
A_QPOS, A_QVEL, A_AFRC, A_SDATA, A_CTRL, A_QFRC, A_XPOS, A_XMAT = range(8)
A_ST, A_IDX, A_PAR, A_QR, A_QDR, A_QDDR, A_NOISE, A_L, A_LQPOS, A_C = range(8, 18)
A_LAY, A_CRIT, A_FAULT, A_CHANGE, A_LS, A_LC, A_FF = range(18, 25)
A_FDOF, A_FCOL, A_FROW, A_STRUCT = range(25, 29)
A_GXPOS, A_GXMAT, A_FEET, A_FBOX, A_H, A_M = range(29, 35)
A_G0 = 35  # per group: GA_* slots
GA_PAR, GA_CFG, GA_S, GA_OUT, GA_SARR, GA_CARR, GA_C1, GA_C2, GA_C3, GA_X, GA_Y, GA_FD, GA_IA = (
    range(13)
)
GA = 13

# ---- D: sizes, offsets, codes
D_N, D_T, D_NQ, D_NV, D_NU, D_NSD, D_NBODY, D_NLAY, D_EVERY = range(9)
D_NFR, D_W_ET, D_W_ID, D_W_EF, D_NWORDS, D_NROWS, D_NG = range(9, 16)
D_NGEOM, D_FEET = range(16, 18)
D_G0 = 18  # per group: GD_* entries
GD_KIND, GD_START, GD_STOP, GD_RESET, GD_FF, GD_CORR, GD_NFD, GD_NIA = range(8)
GD = 8

# ---- F: scalars
F_THR = 0
F_G0 = 1  # per group: GF_* entries
GF_KP, GF_KD, GF_JFF, GF_LIM, GF_Y0, GF_P1, GF_P2 = range(7)
GF = 7

# controller kinds and correction kinds
KIND_TDC, KIND_PD, KIND_SERVO = 1, 2, 3
CORR_NONE, CORR_LINEAR, CORR_TSM, CORR_FUZZY, CORR_PWL, CORR_ASMC, CORR_PNTSM = range(7)

# modes and the codes beyond detect.Status
SENSE, CONTROL = 1, 2
CODE_FRICTION_LAYOUT = 100  # a friction row is not where the model says
CODE_FIS = 101  # the fuzzy engine refused (its status is in fault[0])


@intrinsic
def _ptr(typingctx, addr):  # pragma: no cover - compiled
    sig = types.voidptr(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


@numba.njit(cache=_CACHE, inline="always")
def _f1(a, n):  # pragma: no cover - compiled
    return numba.carray(_ptr(a), (n,), np.float64)


@numba.njit(cache=_CACHE, inline="always")
def _f2(a, n0, n1):  # pragma: no cover - compiled
    return numba.carray(_ptr(a), (n0, n1), np.float64)


@numba.njit(cache=_CACHE, inline="always")
def _f3(a, n0, n1, n2):  # pragma: no cover - compiled
    return numba.carray(_ptr(a), (n0, n1, n2), np.float64)


@numba.njit(cache=_CACHE, inline="always")
def _i1(a, n):  # pragma: no cover - compiled
    return numba.carray(_ptr(a), (n,), np.int64)


@numba.njit(cache=_CACHE, inline="always")
def _i2(a, n0, n1):  # pragma: no cover - compiled
    return numba.carray(_ptr(a), (n0, n1), np.int64)


@numba.njit(cache=_CACHE)
def _sense(k, A, D, F, st, idx, par, L, C):  # pragma: no cover - compiled
    # the dry-friction constraint's torque of tick k - 1 (rows at fixed places, checked), the
    # feet at the pose of tick k - 1, then post_step: q, qd of tick k, the applied torque of
    # tick k - 1, the contacts of tick k
    nfr = D[D_NFR]
    if nfr > 0:
        words = _i1(A[A_STRUCT], D[D_NWORDS])
        rows = D[D_NROWS]
        et = numba.carray(_ptr(words[D[D_W_ET]]), (rows,), np.int32)
        eid = numba.carray(_ptr(words[D[D_W_ID]]), (rows,), np.int32)
        ef = numba.carray(_ptr(words[D[D_W_EF]]), (rows,), np.float64)
        fdof = _i1(A[A_FDOF], nfr)
        fcol = _i1(A[A_FCOL], nfr)
        frow = _i1(A[A_FROW], nfr)
        for i in range(nfr):
            r = frow[i]
            if et[r] != SK.FRICTION_DOF or eid[r] != fdof[i]:
                return CODE_FRICTION_LAYOUT
            L[4, k - 1, fcol[i]] = ef[r]
    if D[D_FEET]:
        T = D[D_T]
        G = SK.MAX_SOLE_GEOMS
        SK.feet_into(
            k - 1, _f2(A[A_GXPOS], D[D_NGEOM], 3), _f2(A[A_GXMAT], D[D_NGEOM], 9),
            _i2(A[A_FEET], 2, G), _f2(A[A_FBOX], 2 * G, 6), C, _f2(A[A_H], T, 2), _f1(A[A_M], T),
        )  # fmt: skip
    qpos = _f1(A[A_QPOS], D[D_NQ])
    qvel = _f1(A[A_QVEL], D[D_NV])
    afrc = _f1(A[A_AFRC], D[D_NU])
    sd = _f1(A[A_SDATA], D[D_NSD])
    lay = _i2(A[A_LAY], D[D_NLAY], 4)
    SK.post_step(k, qpos, qvel, afrc, sd, idx, par, st, L, lay, C, F[F_THR], D[D_EVERY])
    return 0


@numba.njit(cache=_CACHE)
def _tdc(k, g, a, m, A, D, F, st, qr, qdr, qddr, change, fault):  # pragma: no cover - compiled
    # TDC.torque (+ its correction's compute) of group g on joints a .. a + m; 0 or the
    # controller's refusal code
    ab = A_G0 + g * GA
    db = D_G0 + g * GD
    cpar = _f2(A[ab + GA_PAR], CK.PAR_ROWS, m)
    cfg = _f1(A[ab + GA_CFG], CK.CFG_ROWS)
    S = _f2(A[ab + GA_S], CK.S_ROWS, m)
    if D[db + GD_RESET] != 0 and change[k]:  # TDC.reset_s(): a contact change
        for i in range(m):
            S[CK.ST_Z, i] = -S[CK.ST_ED, i]
            S[CK.ST_S, i] = 0.0
            S[CK.ST_DS, i] = 0.0
    b = a + m
    corr = D[db + GD_CORR]
    fb = F_G0 + g * GF
    if corr == CORR_PNTSM:  # VariantTDC.torque: e = q_ref - q into the correction's buffer
        err = _f1(A[ab + GA_C1], m)
        for i in range(m):
            err[i] = qr[k, a + i] - st[0, a + i]
    code = CK.tdc_pre(
        st[0, a:b], st[1, a:b], qr[k, a:b], qdr[k, a:b], qddr[k, a:b], st[3, a:b], cpar, cfg, S
    )
    if code:
        return code
    s = S[CK.NX + CK.ST_S]
    c = S[CK.NX + CK.ST_CORR]
    if corr == CORR_LINEAR:  # LinearCorrection.compute: np.multiply(gain, s, out=c)
        gain = _f1(A[ab + GA_C1], m)
        for i in range(m):
            c[i] = gain[i] * s[i]
    elif corr == CORR_TSM:
        CK.tsm_output(s, _f1(A[ab + GA_C1], m), _f1(A[ab + GA_C2], m), c)
    elif corr == CORR_FUZZY:  # FuzzyCorrection.compute
        x = _f2(A[ab + GA_X], m, 2)
        y = _f1(A[ab + GA_Y], m)
        fd = _f1(A[ab + GA_FD], D[db + GD_NFD])
        ia = _i1(A[ab + GA_IA], D[db + GD_NIA])
        CK.fuzzy_inputs(s, S[CK.NX + CK.ST_DS], _f1(A[ab + GA_C1], m), _f1(A[ab + GA_C2], m), x)
        if ia[FK.H_GENERAL]:
            status = FK.evaluate_general(x, y, fd, ia)
        else:
            status = FK.evaluate_into(x, y, fd, ia)
        if status:
            fault[0] = status
            return -CODE_FIS
        CK.fuzzy_output(y, F[fb + GF_Y0], _f1(A[ab + GA_C3], m), c)
    elif corr == CORR_PWL:  # PwlCorrection.compute
        CK.pwl_output(
            s, S[CK.NX + CK.ST_DS], _f1(A[ab + GA_C1], m), _f1(A[ab + GA_C2], m),
            _f1(A[ab + GA_C3], m), _f1(A[ab + GA_X], 4), _f3(A[ab + GA_Y], 2, 3, 4), F[fb + GF_P1],
            c,
        )  # fmt: skip
    elif corr == CORR_ASMC:  # AsmcCorrection.compute (K_k in C1, K_{k+1} proposed in FD)
        CK.asmc_output(
            s, _f1(A[ab + GA_C1], m), _f1(A[ab + GA_C2], m), _f1(A[ab + GA_C3], m),
            _f1(A[ab + GA_X], m), F[fb + GF_P1], c, _f1(A[ab + GA_FD], m),
        )  # fmt: skip
    elif corr == CORR_PNTSM:  # PntsmCorrection.compute, ed the proposed row of the state
        CK.pntsm_output(
            _f1(A[ab + GA_C1], m), S[CK.NX + CK.ST_ED], _f1(A[ab + GA_C2], m), F[fb + GF_P1],
            _f1(A[ab + GA_C3], m), _f1(A[ab + GA_X], m), F[fb + GF_P2], cpar[CK.PAR_KP],
            cpar[CK.PAR_KD], c,
        )  # fmt: skip
    code = CK.tdc_post(cpar, cfg, S)
    if code == 0 and corr == CORR_ASMC:  # VariantTDC: commit() after an accepted call
        gain = _f1(A[ab + GA_C1], m)
        nxt = _f1(A[ab + GA_FD], m)
        for i in range(m):
            gain[i] = nxt[i]
    return code


@numba.njit(cache=_CACHE)
def _servo(k, g, a, m, F, st, qr, qdr, qddr, out):  # pragma: no cover - compiled
    # PDServo.torque: the same operations in the same order as its numpy calls
    fb = F_G0 + g * GF
    kp = F[fb + GF_KP]
    kd = F[fb + GF_KD]
    jff = F[fb + GF_JFF]
    lim = F[fb + GF_LIM]
    for i in range(m):
        t = (qr[k, a + i] - st[0, a + i]) * kp
        t += (qdr[k, a + i] - st[1, a + i]) * kd
        if jff != 0.0:
            t += qddr[k, a + i] * jff
        if lim >= 0.0:  # np.clip(t, -lim, lim)
            t = min(max(t, -lim), lim)
        out[i] = t


@numba.njit(cache=_CACHE)
def tick(k, mode, A, D, F):  # pragma: no cover - compiled
    """Tick ``k``: with ``mode & SENSE`` read the state the last step left, with ``mode &
    CONTROL`` compute and apply the commands. Returns 0, a :class:`~tdcflc.sim.detect.Status`
    code (``fault[0]`` the joint, -1 the base), or ``CODE_FRICTION_LAYOUT`` / ``CODE_FIS``."""
    n = D[D_N]
    T = D[D_T]
    st = _f2(A[A_ST], 4, n)
    idx = _i2(A[A_IDX], 3, n)
    par = _f2(A[A_PAR], 4, n)
    L = _f3(A[A_L], 6, T, n)
    C = _f2(A[A_C], T, 5)
    if mode & SENSE:
        code = _sense(k, A, D, F, st, idx, par, L, C)
        if code:
            return code
    if not mode & CONTROL:
        return 0
    qr = _f2(A[A_QR], T, n)
    qdr = _f2(A[A_QDR], T, n)
    qddr = _f2(A[A_QDDR], T, n)
    change = numba.carray(_ptr(A[A_CHANGE]), (T,), np.bool_)
    fault = _i1(A[A_FAULT], 1)
    ff = _f2(A[A_FF], T, n)
    ls = _f2(A[A_LS], T, n)
    lc = _f2(A[A_LC], T, n)
    refused = -1
    for g in range(D[D_NG]):
        db = D_G0 + g * GD
        ab = A_G0 + g * GA
        kind = D[db + GD_KIND]
        a = D[db + GD_START]
        m = D[db + GD_STOP] - a
        out = _f1(A[ab + GA_OUT], m)
        code = 0
        if kind == KIND_TDC:
            code = _tdc(k, g, a, m, A, D, F, st, qr, qdr, qddr, change, fault)
            if code == -CODE_FIS:
                return CODE_FIS
        elif kind == KIND_PD:
            b = a + m
            code = CK.pd_step(
                st[0, a:b], st[1, a:b], qr[k, a:b], qdr[k, a:b], qddr[k, a:b], st[3, a:b],
                _f2(A[ab + GA_PAR], 3, m), _f2(A[ab + GA_S], 2, m),
            )  # fmt: skip
        else:
            _servo(k, g, a, m, F, st, qr, qdr, qddr, out)
        if code:  # the controller refused (NonFiniteError at joint (code - 1) % m)
            refused = a + min(max((code - 1) % m, 0), m - 1)
            break
        use_ff = D[db + GD_FF] != 0
        for i in range(m):
            t = out[i]
            if use_ff:
                t += ff[k, a + i]
            st[2, a + i] = t
        sarr = _f1(A[ab + GA_SARR], m)
        carr = _f1(A[ab + GA_CARR], m)
        for i in range(m):
            ls[k, a + i] = sarr[i]
            lc[k, a + i] = carr[i]
    code = SK.pre_step(
        k, st, idx, par, qr, _f2(A[A_NOISE], T, n), L, _f2(A[A_LQPOS], T, D[D_NQ]),
        _f1(A[A_QPOS], D[D_NQ]), _f2(A[A_XPOS], D[D_NBODY], 3), _f2(A[A_XMAT], D[D_NBODY], 9),
        _f1(A[A_CTRL], D[D_NU]), _f1(A[A_QFRC], D[D_NV]), _f1(A[A_CRIT], 5), fault,
    )  # fmt: skip
    if refused >= 0 and code == 0:
        fault[0] = refused
        return 1  # Status.NON_FINITE
    return code


def dependencies() -> tuple[str, ...]:
    """The files whose compiled functions :func:`tick` calls (its cache depends on them)."""
    return tuple(os.path.abspath(p) for p in (CK.__file__, FK.__file__, SK.__file__))
