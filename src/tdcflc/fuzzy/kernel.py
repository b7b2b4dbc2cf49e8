"""The compiled Mamdani kernel (numba, ``cache=True``).

Everything a FIS needs at run time is packed at build time into one float64 array ``fd`` and
one int64 array ``ia`` (layout: :func:`tdcflc.fuzzy.packing.pack`); the scratch space is the
tail of ``fd`` (each evaluator owns its copy). A call therefore passes four arrays and
allocates nothing.

All compiled code lives in this one file on purpose: numba's disk cache is invalidated by the
modification time of the file that holds the cached function only, so code (or constants)
inlined from another module could be served stale from the cache. That is why the module is
longer than the project's 400-line mark.

Sugeno systems run on :func:`evaluate_sugeno`, column by column over blocks of points (its
scratch follows the point path's in fd): the same products and sums in the same order as the
point-by-point Sugeno branch of :func:`evaluate_general`, with the loops over points vectorised
by the compiler. Its gaussmf takes an exp of its own that vectorises (``_gauss_column``,
within 1 ulp of libm's), so a system with gaussmf inputs differs from the point path in the
last bits (at most 1e-12 of the output's magnitude); without gaussmf the bits are the same.

Exact centroid (paper §2.2, "center of area"): the output range is cut at every breakpoint of
every output set, so each set is linear on each segment. On a segment the implied sets
(``min(alpha, mu)`` or ``alpha * mu``) and their aggregate are linear between the points where
two of the lines involved cross; those points are computed, the aggregate is evaluated there and
area and moment are integrated in closed form. With ``probor`` aggregation the aggregate is a
polynomial between those points and is integrated by Gauss-Legendre quadrature of sufficient
order (exact up to rounding).
"""

from __future__ import annotations

import math

import numba
import numpy as np

# --- header of ``ia`` (indices into the int array) --------------------------------------------
H_N_IN, H_N_OUT, H_N_RULES = 0, 1, 2
H_AND, H_OR, H_IMP, H_AGG, H_DEFUZZ = 3, 4, 5, 6, 7
H_SAMPLED, H_N_SAMPLES, H_CLIP, H_N_GL = 8, 9, 10, 11
H_MF_START, H_MF_KIND, H_ANT, H_CONN, H_CONS = 12, 13, 14, 15, 16
H_OUT_NSETS, H_KNOT_START, H_SEGVAL_START, H_SAMP_START = 17, 18, 19, 20
H_K_MAX, H_MAX_CAND, H_MAX_PIECES = 21, 22, 23
H_F_IN_RANGE, H_F_MF_PAR, H_F_WEIGHT, H_F_OUT_RANGE, H_F_DEFAULT = 24, 25, 26, 27, 28
H_F_KNOTS, H_F_SEGVAL, H_F_SAMP, H_F_GL_X, H_F_GL_W = 29, 30, 31, 32, 33
H_N_MF = 34
H_SEGACT_START, H_SEGACT = 35, 36  # per output: per segment, the sets non-zero there
H_PIV_START, H_PIV_RULES, H_DENSE, H_N_DENSE = 37, 38, 39, 40  # sparse rule firing
H_HAS_NOT = 41  # 1 if some clause is negated
H_W_BASE = 42  # start of the scratch region at the end of fd
H_TYPE = 43  # 0 Mamdani, 1 Sugeno
H_F_OUT_SCALE = 44  # per output: 2**e, the knots and samples are stored divided by it
H_F_SUG_COEF = 45  # Sugeno: per output function, n_in coefficients then the constant
H_SUG_START = 46  # Sugeno: per output, index of its first output function
H_CONN_OTHER = 47  # 1 if a rule's connective is one of Octave's norms (kernel._fire_other)
H_MF_OTHER = 48  # 1 if an input uses a kind after the first five (kernel._mf_any)
H_GENERAL = 49  # 1: not evaluate_into (Sugeno: evaluate_sugeno; H_MF_OTHER, H_CONN_OTHER, H_HEDGED)
H_HEDGED = 50  # 1 if a clause is hedged (Octave): MF m's degree is raised to fd[H_F_HEDGE + m]
H_F_HEDGE = 51
H_W_SUGENO = 52  # Sugeno: start of evaluate_sugeno's block scratch (in fd)
HEADER_SIZE = 53

# operator codes (positions in tdcflc.fuzzy.operators)
AND_MIN, AND_PROD = 0, 1
OR_MAX, OR_PROBOR = 0, 1
IMP_MIN, IMP_PROD = 0, 1
AGG_MAX, AGG_SUM, AGG_PROBOR = 0, 1, 2
DF_CENTROID, DF_BISECTOR, DF_MOM, DF_SOM, DF_LOM = 0, 1, 2, 3, 4
DF_WTAVER, DF_WTSUM = 0, 1  # Sugeno
# rule connective codes: 0 and-min, 1 and-prod, 2 or-max, 3 or-probor, then the other T-norms
# (2 + T-norm code: 4 .. 8) and S-norms (16 + S-norm code: 18 .. 22)
OP_TNORM0, OP_SNORM0 = 2, 16
# H_SAMPLED: 0 exact, 1 MATLAB's sampled sum, 2 dense trapezoid rule (exotic operators)
SAMPLED_MATLAB, SAMPLED_DENSE = 1, 2
PROBOR_SUBDIV = 16  # linear pieces per sub-interval for non-centroid defuzzifiers with probor


@numba.njit(cache=True, inline="always", error_model="numpy")
def _mf(kind, p0, p1, p2, p3, x):
    """Membership degree (MATLAB semantics, see membership.py)."""
    if kind == 0:  # trimf [a b c]
        if x == p1:
            return 1.0
        if p0 < x < p1:
            return (x - p0) / (p1 - p0)
        if p1 < x < p2:
            return (p2 - x) / (p2 - p1)
        return 0.0
    if kind == 1:  # trapmf [a b c d]
        if x >= p1:
            y1 = 1.0
        elif x < p0:
            y1 = 0.0
        else:
            y1 = (x - p0) / (p1 - p0)
        if x <= p2:
            y2 = 1.0
        elif x > p3:
            y2 = 0.0
        else:
            y2 = (p3 - x) / (p3 - p2)
        return y1 if y1 < y2 else y2
    if kind == 2:  # gaussmf [sigma c]
        z = (x - p1) / p0
        return math.exp(-0.5 * z * z)
    if kind == 3:  # gbellmf [a b c]
        return 1.0 / (1.0 + abs((x - p2) / p0) ** (2.0 * p1))
    # sigmf [a c]
    return 1.0 / (1.0 + math.exp(-p0 * (x - p1)))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _mf_any(kind, p0, p1, p2, p3, x):
    """Every kind (a FIS that uses the kinds after the first five; see H_MF_OTHER)."""
    if kind < 5:
        return _mf(kind, p0, p1, p2, p3, x)
    return _mf_more(kind, p0, p1, p2, p3, x)


@numba.njit(cache=True, error_model="numpy")
def _sig(a, c, x):
    return 1.0 / (1.0 + math.exp(-a * (x - c)))


@numba.njit(cache=True, error_model="numpy")
def _zspl(a, b, x):
    """MATLAB zmf [a b]; a >= b is a step at the midpoint."""
    m = a + 0.5 * (b - a)
    if a >= b:
        return 1.0 if x <= m else 0.0
    if x <= a:
        return 1.0
    if x <= m:
        t = (x - a) / (b - a)
        return 1.0 - 2.0 * t * t
    if x < b:
        t = (b - x) / (b - a)
        return 2.0 * t * t
    return 0.0


@numba.njit(cache=True, error_model="numpy")
def _sspl(a, b, x):
    """MATLAB smf [a b]; a >= b is a step at the midpoint."""
    m = a + 0.5 * (b - a)
    if a >= b:
        return 1.0 if x >= m else 0.0
    if x <= a:
        return 0.0
    if x <= m:
        t = (x - a) / (b - a)
        return 2.0 * t * t
    if x < b:
        t = (b - x) / (b - a)
        return 1.0 - 2.0 * t * t
    return 1.0


@numba.njit(cache=True, error_model="numpy")
def _mf_more(kind, p0, p1, p2, p3, x):
    """The kinds after the first five (codes of membership.KINDS)."""
    if kind == 5:  # gauss2mf [s1 c1 s2 c2]
        y = 1.0
        if x <= p1:
            z = (x - p1) / p0
            y = math.exp(-0.5 * z * z)
        if x >= p3:
            z = (x - p3) / p2
            y *= math.exp(-0.5 * z * z)
        return y
    if kind == 6:  # dsigmf [a1 c1 a2 c2]
        return abs(_sig(p0, p1, x) - _sig(p2, p3, x))
    if kind == 7:  # psigmf
        return _sig(p0, p1, x) * _sig(p2, p3, x)
    if kind == 8:  # zmf [a b]
        return _zspl(p0, p1, x)
    if kind == 9:  # smf [a b]
        return _sspl(p0, p1, x)
    if kind == 10:  # pimf [a b c d]
        return _sspl(p0, p1, x) * _zspl(p2, p3, x)
    if kind == 11:  # linsmf [a b]
        if x < p0:
            return 0.0
        if x >= p1:
            return 1.0
        return (x - p0) / (p1 - p0)
    # linzmf [a b]
    if x < p0:
        return 1.0
    if x >= p1:
        return 0.0
    return (p1 - x) / (p1 - p0)


@numba.njit(cache=True, error_model="numpy")
def _tnorm(code, a, b):
    """T-norm of operators.TNORMS[code] (0 min, 1 prod, 2 einstein, 3 hamacher, 4 bounded
    difference, 5 drastic)."""
    if code == 0:
        return a if a < b else b
    if code == 1:
        return a * b
    if code == 2:
        return a * b / (2.0 - (a + b - a * b))
    if code == 3:
        d = a + b - a * b
        return a * b / d if d > 0.0 else 0.0
    if code == 4:
        v = a + b - 1.0
        return v if v > 0.0 else 0.0
    if code == 6:  # nilpotent minimum
        return (a if a < b else b) if a + b > 1.0 else 0.0
    if b == 1.0:
        return a
    if a == 1.0:
        return b
    return 0.0


@numba.njit(cache=True, error_model="numpy")
def _snorm(code, a, b):
    """S-norm of operators.SNORMS[code] (0 max, 1 probor, 2 bounded sum, 3 einstein,
    4 hamacher, 5 drastic)."""
    if code == 0:
        return a if a > b else b
    if code == 1:
        return a + b - a * b
    if code == 2:
        v = a + b
        return v if v < 1.0 else 1.0
    if code == 3:
        return (a + b) / (1.0 + a * b)
    if code == 4:
        d = 1.0 - a * b
        return (a + b - 2.0 * a * b) / d if d > 0.0 else 1.0
    if code == 6:  # nilpotent maximum
        return (a if a > b else b) if a + b < 1.0 else 1.0
    if b == 0.0:
        return a
    if a == 0.0:
        return b
    return 1.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _imp_agg(f, a, mu, imp, agg):
    """Aggregate f with one rule's implied degree: implication (min | prod) of its strength a
    and the set's membership mu, then aggregation (max | sum | probor) into f."""
    v = (a if a < mu else mu) if imp == IMP_MIN else a * mu
    if agg == AGG_MAX:
        if v > f:
            f = v
    elif agg == AGG_SUM:
        f += v
    else:
        f = f + v - f * v
    return f


@numba.njit(cache=True, error_model="numpy")
def _imp_agg_any(f, a, mu, imp, agg):
    """_imp_agg for every T-norm implication and S-norm aggregation: the sampled paths (the
    exact path sees only min/prod and max/sum/probor, see packing.EXACT_*)."""
    v = _tnorm(imp, a, mu)
    if agg == AGG_SUM:
        return f + v
    return _snorm(0 if agg == AGG_MAX else agg - 1, f, v)


@numba.njit(cache=True, error_model="numpy")
def _agg_at(t, seg, o_nsets, segval0, fd, work, w_alpha, w_cset, w_act, n_act, imp, agg):
    """Aggregated membership at parameter t in [0, 1] of a segment."""
    f = 0.0
    for q in range(n_act):
        c = int(work[w_act + q])
        k = int(work[w_cset + c])
        base = segval0 + (seg * o_nsets + k) * 2
        vl = fd[base]
        vr = fd[base + 1]
        mu = vl + (vr - vl) * t
        f = _imp_agg(f, work[w_alpha + c], mu, imp, agg)
    return f


@numba.njit(cache=True, inline="always", error_model="numpy")
def _add_cross(p0, p1, q0, q1, work, w_cand, nc):
    d0 = p0 - q0
    d1 = p1 - q1
    if (d0 < 0.0 < d1) or (d1 < 0.0 < d0):
        work[w_cand + nc] = d0 / (d0 - d1)
        return nc + 1
    return nc


@numba.njit(cache=True, inline="always", error_model="numpy")
def _record_fired(work, w_fire, nf, r, f):
    """Append rule r with strength f to the fired list at work[w_fire:] if f > 0; new count."""
    if f > 0.0:
        work[w_fire + 2 * nf] = r
        work[w_fire + 2 * nf + 1] = f
        return nf + 1
    return nf


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sort_candidates(work, w_cand, nc):
    """Insertion sort of the nc break parameters at work[w_cand:] (nc is small)."""
    for i in range(1, nc):
        v = work[w_cand + i]
        j = i - 1
        while j >= 0 and work[w_cand + j] > v:
            work[w_cand + j + 1] = work[w_cand + j]
            j -= 1
        work[w_cand + j + 1] = v


@numba.njit(cache=True, error_model="numpy")
def _output_sampled(o, fd, ia, work, w_alpha, w_cset, w_samp, n_comp, default, osc):
    """Output o from samples of the output range: MATLAB (NumSamplePoints samples,
    sum(y * mu) / sum(mu)) or the dense trapezoid rule (H_SAMPLED = 2, Octave's norms)."""
    imp = ia[H_IMP]
    agg = ia[H_AGG]
    defz = ia[H_DEFUZZ]
    o_nsets = ia[ia[H_OUT_NSETS] + o]
    ns = ia[H_N_SAMPLES]
    sbase = ia[H_F_SAMP] + ia[ia[H_SAMP_START] + o]
    fmax = 0.0
    for j in range(ns):
        v = 0.0
        for q in range(n_comp):
            a = work[w_alpha + q]
            if a <= 0.0:
                continue
            mu = fd[sbase + ns + j * o_nsets + int(work[w_cset + q])]
            v = _imp_agg_any(v, a, mu, imp, agg)
        work[w_samp + j] = v
        if v > fmax:
            fmax = v
    total = 0.0
    mom = 0.0
    for j in range(ns):
        total += work[w_samp + j]
        mom += fd[sbase + j] * work[w_samp + j]
    if ia[H_SAMPLED] == SAMPLED_DENSE:  # trapezoid rule: the end samples count half
        e0 = 0.5 * work[w_samp]
        e1 = 0.5 * work[w_samp + ns - 1]
        total -= e0 + e1
        mom -= fd[sbase] * e0 + fd[sbase + ns - 1] * e1
    if total <= 0.0:
        return default
    if defz == DF_CENTROID:
        return (mom / total) * osc
    if defz == DF_BISECTOR:
        acc = 0.0
        for j in range(ns):
            acc += work[w_samp + j]
            if acc >= 0.5 * total:
                return fd[sbase + j] * osc
        return fd[sbase + ns - 1] * osc
    first = -1
    last = -1
    cnt = 0
    s = 0.0
    for j in range(ns):
        if work[w_samp + j] == fmax:
            if first < 0:
                first = j
            last = j
            cnt += 1
            s += fd[sbase + j]
    if defz == DF_MOM:
        return (s / cnt) * osc
    if defz == DF_SOM:
        return fd[sbase + first] * osc
    return fd[sbase + last] * osc


@numba.njit(cache=True, inline="always", error_model="numpy")
def _output(o, fd, ia, work, w_alpha, w_cset, w_act, w_cand, w_piece, w_samp, w_fire, nf):
    """Defuzzified value of output ``o`` given the ``nf`` fired rules (index, strength) at
    work[w_fire:]."""
    n_out = ia[H_N_OUT]
    imp = ia[H_IMP]
    agg = ia[H_AGG]
    defz = ia[H_DEFUZZ]
    o_nsets = ia[ia[H_OUT_NSETS] + o]
    default = fd[ia[H_F_DEFAULT] + o]
    osc = fd[ia[H_F_OUT_SCALE] + o]  # knots and samples are stored divided by osc
    # components: one per output set (max aggregation: max over its rules) or one per rule
    n_comp = 0
    fired = False  # every fired rule has strength > 0
    if agg == AGG_MAX:
        for k in range(o_nsets):
            work[w_alpha + k] = 0.0
            work[w_cset + k] = k
        for q in range(nf):
            r = int(work[w_fire + 2 * q])
            c = ia[ia[H_CONS] + r * n_out + o]
            if c > 0:
                fired = True
                fr = work[w_fire + 2 * q + 1]
                if fr > work[w_alpha + c - 1]:
                    work[w_alpha + c - 1] = fr
        n_comp = o_nsets
    else:
        for q in range(nf):
            r = int(work[w_fire + 2 * q])
            c = ia[ia[H_CONS] + r * n_out + o]
            fr = work[w_fire + 2 * q + 1]
            if c > 0 and fr > 0.0:
                work[w_alpha + n_comp] = fr
                work[w_cset + n_comp] = c - 1
                n_comp += 1
        fired = n_comp > 0
    if not fired:
        return default

    if ia[H_SAMPLED] != 0:  # MATLAB's sampled sum, or the dense trapezoid rule
        return _output_sampled(o, fd, ia, work, w_alpha, w_cset, w_samp, n_comp, default, osc)

    # ---- exact path ---------------------------------------------------------------------------
    kb = ia[ia[H_KNOT_START] + o]
    ke = ia[ia[H_KNOT_START] + o + 1]
    kn0 = ia[H_F_KNOTS]
    segval0 = ia[H_F_SEGVAL] + ia[ia[H_SEGVAL_START] + o]
    sa_start = ia[ia[H_SEGACT_START] + o]  # (n_seg + 1) offsets into sa_sets
    sa_sets = ia[H_SEGACT]
    n_gl = ia[H_N_GL]
    glx0 = ia[H_F_GL_X]
    glw0 = ia[H_F_GL_W]
    need_pieces = defz != DF_CENTROID
    n_piece = 0
    area = 0.0
    moment = 0.0
    for s in range(ke - kb - 1):
        x0 = fd[kn0 + kb + s]
        x1 = fd[kn0 + kb + s + 1]
        h = x1 - x0
        if h <= 0.0:
            continue
        # active components on this segment
        n_act = 0
        if agg == AGG_MAX:  # components are the sets: scan only those non-zero here
            for g in range(ia[sa_start + s], ia[sa_start + s + 1]):
                q = ia[sa_sets + g]
                if work[w_alpha + q] > 0.0:
                    work[w_act + n_act] = q
                    n_act += 1
        else:
            for q in range(n_comp):
                if work[w_alpha + q] <= 0.0:
                    continue
                base = segval0 + (s * o_nsets + int(work[w_cset + q])) * 2
                if fd[base] > 0.0 or fd[base + 1] > 0.0:
                    work[w_act + n_act] = q
                    n_act += 1
        if n_act == 0:
            if need_pieces:
                work[w_piece + 4 * n_piece] = x0
                work[w_piece + 4 * n_piece + 1] = 0.0
                work[w_piece + 4 * n_piece + 2] = x1
                work[w_piece + 4 * n_piece + 3] = 0.0
                n_piece += 1
            continue
        if n_act == 1 and not need_pieces:  # one implied set: closed form on 1 or 2 pieces
            c = int(work[w_act])
            b = segval0 + (s * o_nsets + int(work[w_cset + c])) * 2
            vl = fd[b]
            vr = fd[b + 1]
            a = work[w_alpha + c]
            if imp == IMP_PROD:
                fa = a * vl
                fb = a * vr
                area += 0.5 * h * (fa + fb)
                moment += h * (fa * (2.0 * x0 + x1) + fb * (x0 + 2.0 * x1)) / 6.0
                continue
            fa = a if a < vl else vl
            fb = a if a < vr else vr
            tk = -1.0
            if (vl < a < vr) or (vr < a < vl):
                tk = (a - vl) / (vr - vl)  # kink of min(alpha, mu)
            if tk > 0.0:
                ym = x0 + tk * h
                d1 = ym - x0
                d2 = x1 - ym
                area += 0.5 * d1 * (fa + a) + 0.5 * d2 * (a + fb)
                moment += d1 * (fa * (2.0 * x0 + ym) + a * (x0 + 2.0 * ym)) / 6.0
                moment += d2 * (a * (2.0 * ym + x1) + fb * (ym + 2.0 * x1)) / 6.0
            else:
                area += 0.5 * h * (fa + fb)
                moment += h * (fa * (2.0 * x0 + x1) + fb * (x0 + 2.0 * x1)) / 6.0
            continue
        if n_act == 2 and imp == IMP_MIN and agg == AGG_MAX and not need_pieces:
            # two implied sets max(min(a1, l1(t)), min(a2, l2(t))): the common max-min case
            c = int(work[w_act])
            b = segval0 + (s * o_nsets + int(work[w_cset + c])) * 2
            vl1 = fd[b]
            dv1 = fd[b + 1] - vl1
            a1 = work[w_alpha + c]
            c = int(work[w_act + 1])
            b = segval0 + (s * o_nsets + int(work[w_cset + c])) * 2
            vl2 = fd[b]
            dv2 = fd[b + 1] - vl2
            a2 = work[w_alpha + c]
            work[w_cand] = 0.0
            work[w_cand + 1] = 1.0
            nc = _add_cross(vl1, vl1 + dv1, a1, a1, work, w_cand, 2)
            nc = _add_cross(vl2, vl2 + dv2, a2, a2, work, w_cand, nc)
            nc = _add_cross(vl1, vl1 + dv1, vl2, vl2 + dv2, work, w_cand, nc)
            nc = _add_cross(vl1, vl1 + dv1, a2, a2, work, w_cand, nc)
            nc = _add_cross(a1, a1, vl2, vl2 + dv2, work, w_cand, nc)
            _sort_candidates(work, w_cand, nc)
            ta = 0.0
            m1 = vl1
            m2 = vl2
            fa = max(min(a1, m1), min(a2, m2))
            ya = x0
            for i in range(1, nc):
                tb = work[w_cand + i]
                if tb <= ta:
                    continue
                m1 = vl1 + dv1 * tb
                m2 = vl2 + dv2 * tb
                fb = max(min(a1, m1), min(a2, m2))
                yb = x1 if tb == 1.0 else x0 + tb * h
                dy = yb - ya
                area += 0.5 * dy * (fa + fb)
                moment += dy * (fa * (2.0 * ya + yb) + fb * (ya + 2.0 * yb)) / 6.0
                ta = tb
                fa = fb
                ya = yb
            continue
        # candidate break parameters t in (0, 1)
        work[w_cand + 0] = 0.0
        work[w_cand + 1] = 1.0
        nc = 2
        for qa in range(n_act):
            c = int(work[w_act + qa])
            b = segval0 + (s * o_nsets + int(work[w_cset + c])) * 2
            vl = fd[b]
            vr = fd[b + 1]
            a = work[w_alpha + c]
            if imp == IMP_MIN:
                nc = _add_cross(vl, vr, a, a, work, w_cand, nc)  # kink of min(alpha, mu)
            if agg == AGG_MAX:
                for qb in range(qa + 1, n_act):
                    d = int(work[w_act + qb])
                    bd = segval0 + (s * o_nsets + int(work[w_cset + d])) * 2
                    wl = fd[bd]
                    wr = fd[bd + 1]
                    e = work[w_alpha + d]
                    if imp == IMP_MIN:
                        nc = _add_cross(vl, vr, wl, wr, work, w_cand, nc)
                        nc = _add_cross(vl, vr, e, e, work, w_cand, nc)
                        nc = _add_cross(a, a, wl, wr, work, w_cand, nc)
                    else:
                        nc = _add_cross(a * vl, a * vr, e * wl, e * wr, work, w_cand, nc)
        _sort_candidates(work, w_cand, nc)
        ta = work[w_cand + 0]
        fa = _agg_at(ta, s, o_nsets, segval0, fd, work, w_alpha, w_cset, w_act, n_act, imp, agg)
        for i in range(1, nc):
            tb = work[w_cand + i]
            if tb <= ta:
                continue
            fb = _agg_at(tb, s, o_nsets, segval0, fd, work, w_alpha, w_cset, w_act, n_act, imp, agg)
            ya = x0 + ta * h
            yb = x0 + tb * h
            if tb == 1.0:
                yb = x1
            dy = yb - ya
            if agg != AGG_PROBOR:
                area += 0.5 * dy * (fa + fb)
                moment += dy * (fa * (2.0 * ya + yb) + fb * (ya + 2.0 * yb)) / 6.0
                if need_pieces:
                    work[w_piece + 4 * n_piece] = ya
                    work[w_piece + 4 * n_piece + 1] = fa
                    work[w_piece + 4 * n_piece + 2] = yb
                    work[w_piece + 4 * n_piece + 3] = fb
                    n_piece += 1
            else:
                for g in range(n_gl):
                    tg = ta + (tb - ta) * fd[glx0 + g]
                    fg = _agg_at(
                        tg, s, o_nsets, segval0, fd, work, w_alpha, w_cset, w_act, n_act, imp, agg
                    )
                    yg = x0 + tg * h
                    area += dy * fd[glw0 + g] * fg
                    moment += dy * fd[glw0 + g] * fg * yg
                if need_pieces:
                    fp = fa
                    for g in range(1, PROBOR_SUBDIV + 1):
                        tg = ta + (tb - ta) * g / PROBOR_SUBDIV
                        fg = _agg_at(
                            tg,
                            s,
                            o_nsets,
                            segval0,
                            fd,
                            work,
                            w_alpha,
                            w_cset,
                            w_act,
                            n_act,
                            imp,
                            agg,
                        )
                        work[w_piece + 4 * n_piece] = ya + dy * (g - 1) / PROBOR_SUBDIV
                        work[w_piece + 4 * n_piece + 1] = fp
                        work[w_piece + 4 * n_piece + 2] = ya + dy * g / PROBOR_SUBDIV
                        work[w_piece + 4 * n_piece + 3] = fg
                        n_piece += 1
                        fp = fg
            ta = tb
            fa = fb
    if area <= 0.0:
        return default
    if defz == DF_CENTROID:
        return (moment / area) * osc  # centre of area
    return _defuzz_pieces(work, w_piece, n_piece, defz, area, default / osc) * osc


@numba.njit(cache=True, inline="always", error_model="numpy")
def _piece(area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, tb, fa, ya):
    """The linear piece up to tb of max(min(a1, l1(t)), min(a2, l2(t))) on a segment (the
    arithmetic of _output's two-set branch); returns area, moment, fb, yb."""
    m1 = vl1 + dv1 * tb
    m2 = vl2 + dv2 * tb
    fb = max(min(a1, m1), min(a2, m2))
    yb = x1 if tb == 1.0 else x0 + tb * h
    dy = yb - ya
    area += 0.5 * dy * (fa + fb)
    moment += dy * (fa * (2.0 * ya + yb) + fb * (ya + 2.0 * yb)) / 6.0
    return area, moment, fb, yb


@numba.njit(cache=True, inline="always", error_model="numpy")
def _cross(p0, p1, q0, q1):
    """_add_cross's parameter of the crossing of two lines on [0, 1], or -1.0 when none."""
    d0 = p0 - q0
    d1 = p1 - q1
    if (d0 < 0.0 < d1) or (d1 < 0.0 < d0):
        return d0 / (d0 - d1)
    return -1.0


@numba.njit(cache=True, error_model="numpy")
def _maxmin_ok(ia):
    """True for a FIS that :func:`_evaluate_maxmin` evaluates: one output, min implication,
    max aggregation, the exact centroid, at most two output sets non-zero on any segment."""
    if (
        ia[H_N_OUT] != 1
        or ia[H_SAMPLED] != 0
        or ia[H_IMP] != IMP_MIN
        or ia[H_AGG] != AGG_MAX
        or ia[H_DEFUZZ] != DF_CENTROID
    ):
        return False
    sa_start = ia[ia[H_SEGACT_START]]
    for s in range(ia[ia[H_KNOT_START] + 1] - ia[ia[H_KNOT_START]] - 1):
        if ia[sa_start + s + 1] - ia[sa_start + s] > 2:
            return False
    return True


@numba.njit(cache=True, inline="always", error_model="numpy")
def _centroid_maxmin(fd, ia, work, w_alpha, o_nsets, n_seg, kn0, segval0, sa_start, sa_sets):
    """_output's exact centroid of max aggregation and min implication, given each set's
    strength at work[w_alpha:], on segments with at most two non-zero sets: the same operations
    in the same order as _output's branches for one and two implied sets, so the same bits, with
    the crossings kept in registers and sorted by a network. The output's offsets come from the
    caller (read once per call); returns area and moment (the caller divides)."""
    area = 0.0
    moment = 0.0
    for s in range(n_seg):
        x0 = fd[kn0 + s]
        x1 = fd[kn0 + s + 1]
        h = x1 - x0
        if h <= 0.0:
            continue
        n_act = 0
        c1 = 0
        c2 = 0
        for g in range(ia[sa_start + s], ia[sa_start + s + 1]):
            q = ia[sa_sets + g]
            if work[w_alpha + q] > 0.0:
                if n_act == 0:
                    c1 = q
                else:
                    c2 = q
                n_act += 1
        if n_act == 0:
            continue
        b = segval0 + (s * o_nsets + c1) * 2
        vl1 = fd[b]
        a1 = work[w_alpha + c1]
        if n_act == 1:  # one implied set: closed form on 1 or 2 pieces
            vr = fd[b + 1]
            fa = a1 if a1 < vl1 else vl1
            fb = a1 if a1 < vr else vr
            tk = -1.0
            if (vl1 < a1 < vr) or (vr < a1 < vl1):
                tk = (a1 - vl1) / (vr - vl1)  # kink of min(alpha, mu)
            if tk > 0.0:
                ym = x0 + tk * h
                d1 = ym - x0
                d2 = x1 - ym
                area += 0.5 * d1 * (fa + a1) + 0.5 * d2 * (a1 + fb)
                moment += d1 * (fa * (2.0 * x0 + ym) + a1 * (x0 + 2.0 * ym)) / 6.0
                moment += d2 * (a1 * (2.0 * ym + x1) + fb * (ym + 2.0 * x1)) / 6.0
            else:
                area += 0.5 * h * (fa + fb)
                moment += h * (fa * (2.0 * x0 + x1) + fb * (x0 + 2.0 * x1)) / 6.0
            continue
        dv1 = fd[b + 1] - vl1
        b = segval0 + (s * o_nsets + c2) * 2
        vl2 = fd[b]
        dv2 = fd[b + 1] - vl2
        a2 = work[w_alpha + c2]
        # the crossings in (0, 1], in _output's order, then sorted (a network of 5)
        e1 = vl1 + dv1
        e2 = vl2 + dv2
        t1 = _cross(vl1, e1, a1, a1)
        t2 = _cross(vl2, e2, a2, a2)
        t3 = _cross(vl1, e1, vl2, e2)
        t4 = _cross(vl1, e1, a2, a2)
        t5 = _cross(a1, a1, vl2, e2)
        if t1 > t2:
            t1, t2 = t2, t1
        if t4 > t5:
            t4, t5 = t5, t4
        if t3 > t5:
            t3, t5 = t5, t3
        if t3 > t4:
            t3, t4 = t4, t3
        if t2 > t5:
            t2, t5 = t5, t2
        if t1 > t4:
            t1, t4 = t4, t1
        if t1 > t3:
            t1, t3 = t3, t1
        if t2 > t4:
            t2, t4 = t4, t2
        if t2 > t3:
            t2, t3 = t3, t2
        ta = 0.0
        fa = max(min(a1, vl1), min(a2, vl2))
        ya = x0
        if t1 > ta:
            area, moment, fa, ya = _piece(
                area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, t1, fa, ya
            )
            ta = t1
        if t2 > ta:
            area, moment, fa, ya = _piece(
                area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, t2, fa, ya
            )
            ta = t2
        if t3 > ta:
            area, moment, fa, ya = _piece(
                area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, t3, fa, ya
            )
            ta = t3
        if t4 > ta:
            area, moment, fa, ya = _piece(
                area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, t4, fa, ya
            )
            ta = t4
        if t5 > ta:
            area, moment, fa, ya = _piece(
                area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, t5, fa, ya
            )
            ta = t5
        if 1.0 > ta:
            area, moment, fa, ya = _piece(
                area, moment, x0, x1, h, vl1, dv1, a1, vl2, dv2, a2, 1.0, fa, ya
            )
    return area, moment


@numba.njit(cache=True, error_model="numpy")
def _defuzz_pieces(work, w_piece, n_piece, defz, area, default):
    """Bisector, mom, som, lom of a piecewise-linear set given as (ya, fa, yb, fb) pieces: what
    MATLAB's sampled result converges to as its grid is refined. The bisector is the first point
    where the running area reaches half the total (the total summed from the same pieces, so that
    a symmetric set splits exactly). Where the maximum is reached on plateaus, mom is their mean
    weighted by length (isolated points count for nothing: their share of a refined grid's samples
    tends to 0); where it is reached only at isolated points, mom is their plain mean. som / lom
    are the smallest / largest point where the maximum is reached, isolated or not (what MATLAB
    gives on every grid that holds that point)."""
    if defz == DF_BISECTOR:
        total = 0.0
        for p in range(n_piece):
            total += (
                0.5
                * (work[w_piece + 4 * p + 2] - work[w_piece + 4 * p])
                * (work[w_piece + 4 * p + 1] + work[w_piece + 4 * p + 3])
            )
        target = 0.5 * (total if total > 0.0 else area)
        acc = 0.0
        for p in range(n_piece):
            ya = work[w_piece + 4 * p]
            fa = work[w_piece + 4 * p + 1]
            yb = work[w_piece + 4 * p + 2]
            fb = work[w_piece + 4 * p + 3]
            h = yb - ya
            ap = 0.5 * h * (fa + fb)
            if acc + ap >= target and ap > 0.0:
                rem = target - acc
                k = (fb - fa) / (2.0 * h)
                # solve k s^2 + fa s = rem for s in [0, h] (stable form)
                disc = fa * fa + 4.0 * k * rem
                disc = disc if disc > 0.0 else 0.0
                den = fa + math.sqrt(disc)
                sx = 2.0 * rem / den if den > 0.0 else 0.0
                return ya + (sx if sx < h else h)
            acc += ap
        return work[w_piece + 4 * (n_piece - 1) + 2]
    fmax = 0.0
    for p in range(n_piece):
        if work[w_piece + 4 * p + 1] > fmax:
            fmax = work[w_piece + 4 * p + 1]
        if work[w_piece + 4 * p + 3] > fmax:
            fmax = work[w_piece + 4 * p + 3]
    if fmax <= 0.0:
        return default
    tol = fmax * (1.0 - 1e-12)
    som = math.inf  # over the plateaus
    lom = -math.inf
    length = 0.0
    centre = 0.0
    psom = math.inf  # over the isolated points
    plom = -math.inf
    psum = 0.0
    pcnt = 0
    last = math.nan
    for p in range(n_piece):
        ya = work[w_piece + 4 * p]
        yb = work[w_piece + 4 * p + 2]
        ina = work[w_piece + 4 * p + 1] >= tol
        inb = work[w_piece + 4 * p + 3] >= tol
        if ina and inb and yb > ya:
            length += yb - ya
            centre += (yb - ya) * 0.5 * (ya + yb)
            som = min(som, ya)
            lom = max(lom, yb)
            continue
        if ina and ya != last:
            psom = min(psom, ya)
            plom = max(plom, ya)
            psum += ya
            pcnt += 1
            last = ya
        if inb and yb != last:
            psom = min(psom, yb)
            plom = max(plom, yb)
            psum += yb
            pcnt += 1
            last = yb
    if defz == DF_SOM:
        return min(som, psom)
    if defz == DF_LOM:
        return max(lom, plom)
    if length > 0.0:
        return centre / length  # mean of maximum: the plateaus' centre
    if pcnt == 0:
        return default
    return psum / pcnt


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fire(r, ia, fd, work, w_deg, ant, conn, wgt, n_in):
    """Firing strength of rule r: its clauses combined by and/or, times its weight."""
    op = ia[conn + r]  # 0 and-min, 1 and-prod, 2 or-max, 3 or-probor, 4.. other norms
    rb = ant + r * n_in
    acc = work[w_deg + ia[rb]]
    for j in range(1, n_in):
        d = work[w_deg + ia[rb + j]]
        if op == 0:
            acc = acc if acc < d else d
        elif op == 1:
            acc *= d
        elif op == 2:
            acc = acc if acc > d else d
        else:
            acc = acc + d - acc * d
    return acc * fd[wgt + r]


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fire_other(r, ia, fd, work, w_deg, ant, conn, wgt, n_in):
    """_fire for a FIS whose connectives include Octave's norms (codes >= 4); kept apart so that
    the common path compiles exactly as before."""
    op = ia[conn + r]
    rb = ant + r * n_in
    acc = work[w_deg + ia[rb]]
    for j in range(1, n_in):
        d = work[w_deg + ia[rb + j]]
        if op == 0:
            acc = acc if acc < d else d
        elif op == 1:
            acc *= d
        elif op == 2:
            acc = acc if acc > d else d
        elif op == 3:
            acc = acc + d - acc * d
        elif op < OP_SNORM0:
            acc = _tnorm(op - OP_TNORM0, acc, d)
        else:
            acc = _snorm(op - OP_SNORM0, acc, d)
    return acc * fd[wgt + r]


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sugeno(o, fd, ia, work, w_x, w_fire, nf):
    """Output ``o`` of a Sugeno FIS: sum(w z) / sum(w) (wtaver) or sum(w z) (wtsum), with z the
    constant or linear output function of each fired rule at the (clipped) inputs. The strengths
    are divided by the largest one first, so tiny strengths keep their precision."""
    n_in = ia[H_N_IN]
    n_out = ia[H_N_OUT]
    cons = ia[H_CONS]
    wmax = 0.0
    for q in range(nf):
        r = int(work[w_fire + 2 * q])
        if ia[cons + r * n_out + o] > 0:
            f = work[w_fire + 2 * q + 1]
            if f > wmax:
                wmax = f
    if wmax <= 0.0:
        return fd[ia[H_F_DEFAULT] + o]
    coef = ia[H_F_SUG_COEF]
    first = ia[ia[H_SUG_START] + o]
    num = 0.0
    den = 0.0
    for q in range(nf):
        r = int(work[w_fire + 2 * q])
        c = ia[cons + r * n_out + o]
        if c > 0:
            wn = work[w_fire + 2 * q + 1] / wmax
            b = coef + (first + c - 1) * (n_in + 1)
            z = fd[b + n_in]
            for j in range(n_in):
                z += fd[b + j] * work[w_x + j]
            num += wn * z
            den += wn
    if ia[H_DEFUZZ] == DF_WTAVER:
        return num / den
    return num * wmax


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fire_and2(r, ia, fd, work, w_deg, ant, wgt):
    """_fire of a two-clause and-min rule: the same min and product."""
    rb = ant + 2 * r
    acc = work[w_deg + ia[rb]]
    d = work[w_deg + ia[rb + 1]]
    acc = acc if acc < d else d
    return acc * fd[wgt + r]


@numba.njit(cache=True, error_model="numpy")
def _evaluate_maxmin(x, out, fd, ia):
    """evaluate_into for a FIS of :func:`_maxmin_ok` (inputs already checked): the same
    memberships and firing strengths, each set's strength kept as the rules fire (max is exact,
    so the order does not matter) instead of a list of fired rules, then
    :func:`_centroid_maxmin`."""
    n_in = ia[H_N_IN]
    n_mf = ia[H_N_MF]
    work = fd
    w_deg = ia[H_W_BASE]
    w_alpha = w_deg + 2 * n_mf + 2 + 2 * ia[H_N_RULES]
    o_nsets = ia[ia[H_OUT_NSETS]]
    mf_start = ia[H_MF_START]
    mf_kind = ia[H_MF_KIND]
    mf_par = ia[H_F_MF_PAR]
    in_range = ia[H_F_IN_RANGE]
    ant = ia[H_ANT]
    conn = ia[H_CONN]
    wgt = ia[H_F_WEIGHT]
    cons = ia[H_CONS]
    clip = ia[H_CLIP] == 1
    has_not = ia[H_HAS_NOT] == 1
    piv_start = ia[H_PIV_START]
    piv_rules = ia[H_PIV_RULES]
    dense = ia[H_DENSE]
    n_dense = ia[H_N_DENSE]
    default = fd[ia[H_F_DEFAULT]]
    osc = fd[ia[H_F_OUT_SCALE]]
    kb = ia[ia[H_KNOT_START]]
    n_seg = ia[ia[H_KNOT_START] + 1] - kb - 1
    kn0 = ia[H_F_KNOTS] + kb
    segval0 = ia[H_F_SEGVAL] + ia[ia[H_SEGVAL_START]]
    sa_start = ia[ia[H_SEGACT_START]]
    sa_sets = ia[H_SEGACT]
    and2 = n_in == 2  # two inputs, every rule an and-min: _fire's arithmetic without its loop
    for r in range(ia[H_N_RULES]):
        if ia[conn + r] != 0:
            and2 = False
    for i in range(x.shape[0]):
        for j in range(n_in):
            v = x[i, j]
            if clip:
                lo = fd[in_range + 2 * j]
                hi = fd[in_range + 2 * j + 1]
                v = lo if v < lo else (hi if v > hi else v)
            for m in range(ia[mf_start + j], ia[mf_start + j + 1]):
                p = mf_par + 4 * m
                d = _mf(ia[mf_kind + m], fd[p], fd[p + 1], fd[p + 2], fd[p + 3], v)
                work[w_deg + 2 * m] = d
                if has_not:
                    work[w_deg + 2 * m + 1] = 1.0 - d
        work[w_deg + 2 * n_mf] = 1.0
        work[w_deg + 2 * n_mf + 1] = 0.0
        for k in range(o_nsets):
            work[w_alpha + k] = 0.0
        fired = False
        for m in range(n_mf):
            if work[w_deg + 2 * m] > 0.0:
                for k in range(ia[piv_start + m], ia[piv_start + m + 1]):
                    r = ia[piv_rules + k]
                    if and2:
                        f = _fire_and2(r, ia, fd, work, w_deg, ant, wgt)
                    else:
                        f = _fire(r, ia, fd, work, w_deg, ant, conn, wgt, n_in)
                    c = ia[cons + r]
                    if f > 0.0 and c > 0:
                        fired = True
                        if f > work[w_alpha + c - 1]:
                            work[w_alpha + c - 1] = f
        for k in range(n_dense):
            r = ia[dense + k]
            f = _fire(r, ia, fd, work, w_deg, ant, conn, wgt, n_in)
            c = ia[cons + r]
            if f > 0.0 and c > 0:
                fired = True
                if f > work[w_alpha + c - 1]:
                    work[w_alpha + c - 1] = f
        if not fired:
            out[i] = default
            continue
        area, moment = _centroid_maxmin(
            fd, ia, work, w_alpha, o_nsets, n_seg, kn0, segval0, sa_start, sa_sets
        )
        out[i] = default if area <= 0.0 else (moment / area) * osc
    return 0


@numba.njit(cache=True, error_model="numpy")
def evaluate_into(x, out, fd, ia):
    """Evaluate the FIS packed in (fd, ia) at the rows of ``x`` into ``out``.

    Returns 0 on success, -1 if the shapes do not match, or 1 + the index of the first row that
    holds a non-finite input (then nothing is written).
    """
    n_in = ia[H_N_IN]
    n_out = ia[H_N_OUT]
    n_rules = ia[H_N_RULES]
    n = x.shape[0]
    if x.shape[1] != n_in or out.size != n * n_out:
        return -1
    of = out  # 1-D, n * n_out (the evaluator passes a flat view for several outputs)
    n_mf = ia[H_N_MF]
    k_max = ia[H_K_MAX]
    work = fd  # the scratch space is the tail of fd, from ia[H_W_BASE] (one array fewer)
    w_deg = ia[H_W_BASE]
    w_fire = w_deg + 2 * n_mf + 2
    w_alpha = w_fire + 2 * n_rules
    w_cset = w_alpha + k_max
    w_act = w_cset + k_max
    w_cand = w_act + k_max
    w_piece = w_cand + ia[H_MAX_CAND]
    w_samp = w_piece + 4 * ia[H_MAX_PIECES]
    mf_start = ia[H_MF_START]
    mf_kind = ia[H_MF_KIND]
    mf_par = ia[H_F_MF_PAR]
    in_range = ia[H_F_IN_RANGE]
    ant = ia[H_ANT]
    conn = ia[H_CONN]
    wgt = ia[H_F_WEIGHT]
    clip = ia[H_CLIP] == 1
    has_not = ia[H_HAS_NOT] == 1
    piv_start = ia[H_PIV_START]
    piv_rules = ia[H_PIV_RULES]
    dense = ia[H_DENSE]
    n_dense = ia[H_N_DENSE]
    for i in range(n):  # every input checked before any work
        for j in range(n_in):
            v = x[i, j]
            if not (v - v == 0.0):  # NaN or inf
                return 1 + i
    if _maxmin_ok(ia):  # the paper's operators, one output: the same bits, faster
        return _evaluate_maxmin(x, out, fd, ia)
    for i in range(n):
        for j in range(n_in):
            v = x[i, j]
            if clip:
                lo = fd[in_range + 2 * j]
                hi = fd[in_range + 2 * j + 1]
                v = lo if v < lo else (hi if v > hi else v)
            for m in range(ia[mf_start + j], ia[mf_start + j + 1]):
                p = mf_par + 4 * m
                d = _mf(ia[mf_kind + m], fd[p], fd[p + 1], fd[p + 2], fd[p + 3], v)
                work[w_deg + 2 * m] = d  # slot of "is"
                if has_not:
                    work[w_deg + 2 * m + 1] = 1.0 - d  # slot of "is not"
        work[w_deg + 2 * n_mf] = 1.0  # slot of an unused input in an and-rule
        work[w_deg + 2 * n_mf + 1] = 0.0  # ... in an or-rule
        # sparse firing: an and-rule with a plain clause on MF m can fire only if mu_m > 0, so
        # only the rules listed under the non-zero MFs are evaluated (plus the "dense" rest)
        nf = 0
        for m in range(n_mf):
            if work[w_deg + 2 * m] > 0.0:
                for k in range(ia[piv_start + m], ia[piv_start + m + 1]):
                    r = ia[piv_rules + k]
                    f = _fire(r, ia, fd, work, w_deg, ant, conn, wgt, n_in)
                    nf = _record_fired(work, w_fire, nf, r, f)
        for k in range(n_dense):
            r = ia[dense + k]
            f = _fire(r, ia, fd, work, w_deg, ant, conn, wgt, n_in)
            nf = _record_fired(work, w_fire, nf, r, f)
        for o in range(n_out):
            of[i * n_out + o] = _output(
                o, fd, ia, work, w_alpha, w_cset, w_act, w_cand, w_piece, w_samp, w_fire, nf
            )
    return 0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fuzzify_row(x, i, fd, ia, w_deg, w_x):
    """Clipped inputs of row i to work[w_x:], memberships ("is", "is not") to work[w_deg:]."""
    work = fd
    n_mf = ia[H_N_MF]
    mf_start = ia[H_MF_START]
    mf_kind = ia[H_MF_KIND]
    mf_par = ia[H_F_MF_PAR]
    in_range = ia[H_F_IN_RANGE]
    for j in range(ia[H_N_IN]):
        v = x[i, j]
        if ia[H_CLIP] == 1:
            lo = fd[in_range + 2 * j]
            hi = fd[in_range + 2 * j + 1]
            v = lo if v < lo else (hi if v > hi else v)
        work[w_x + j] = v
        for m in range(ia[mf_start + j], ia[mf_start + j + 1]):
            p = mf_par + 4 * m
            d = _mf_any(ia[mf_kind + m], fd[p], fd[p + 1], fd[p + 2], fd[p + 3], v)
            if ia[H_HEDGED] == 1:
                e = fd[ia[H_F_HEDGE] + m]
                if e != 1.0:
                    d = d**e
            work[w_deg + 2 * m] = d
            work[w_deg + 2 * m + 1] = 1.0 - d
    work[w_deg + 2 * n_mf] = 1.0
    work[w_deg + 2 * n_mf + 1] = 0.0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fire_rows(fd, ia, w_deg, w_fire):
    """Fire the rules (sparse for and-rules, as in evaluate_into); the number fired."""
    work = fd
    n_in = ia[H_N_IN]
    ant = ia[H_ANT]
    conn = ia[H_CONN]
    wgt = ia[H_F_WEIGHT]
    piv_start = ia[H_PIV_START]
    piv_rules = ia[H_PIV_RULES]
    nf = 0
    for m in range(ia[H_N_MF]):
        if work[w_deg + 2 * m] > 0.0:
            for k in range(ia[piv_start + m], ia[piv_start + m + 1]):
                r = ia[piv_rules + k]
                f = _fire_other(r, ia, fd, work, w_deg, ant, conn, wgt, n_in)
                nf = _record_fired(work, w_fire, nf, r, f)
    for k in range(ia[H_N_DENSE]):
        r = ia[ia[H_DENSE] + k]
        f = _fire_other(r, ia, fd, work, w_deg, ant, conn, wgt, n_in)
        nf = _record_fired(work, w_fire, nf, r, f)
    return nf


@numba.njit(cache=True, error_model="numpy")
def evaluate_general(x, out, fd, ia):
    """:func:`evaluate_into` for every system: Sugeno, every MATLAB membership function and
    Octave's norms. A second kernel, so that the common Mamdani path (the paper's) compiles
    exactly as before; compiled the first time such a system is evaluated. Sugeno systems run
    on :func:`evaluate_sugeno`; the Sugeno branch here is its point-by-point reference.

    Returns as :func:`evaluate_into`, and -2 - i if the output of row i overflowed (possible
    only for a Sugeno system with unclipped inputs; rows before it are written).
    """
    n_in = ia[H_N_IN]
    n_out = ia[H_N_OUT]
    n = x.shape[0]
    if x.shape[1] != n_in or out.size != n * n_out:
        return -1
    for i in range(n):  # every input checked before any work
        for j in range(n_in):
            v = x[i, j]
            if not (v - v == 0.0):
                return 1 + i
    k_max = ia[H_K_MAX]
    w_deg = ia[H_W_BASE]
    w_fire = w_deg + 2 * ia[H_N_MF] + 2
    w_alpha = w_fire + 2 * ia[H_N_RULES]
    w_cset = w_alpha + k_max
    w_act = w_cset + k_max
    w_cand = w_act + k_max
    w_piece = w_cand + ia[H_MAX_CAND]
    w_samp = w_piece + 4 * ia[H_MAX_PIECES]
    w_x = w_samp + ia[H_N_SAMPLES]
    sugeno = ia[H_TYPE] == 1
    for i in range(n):
        _fuzzify_row(x, i, fd, ia, w_deg, w_x)
        nf = _fire_rows(fd, ia, w_deg, w_fire)
        for o in range(n_out):
            if sugeno:
                y = _sugeno(o, fd, ia, fd, w_x, w_fire, nf)
                if not (y - y == 0.0):  # never hand out NaN or inf
                    return -2 - i
            else:
                y = _output(
                    o, fd, ia, fd, w_alpha, w_cset, w_act, w_cand, w_piece, w_samp, w_fire, nf
                )
            out[i * n_out + o] = y
    return 0


# --- the column-wise Sugeno pass (evaluate_sugeno) -------------------------------------------
#: Points per block of :func:`evaluate_sugeno`: its scratch (sized by packing.pack, from
#: ia[H_W_SUGENO]) holds one block's clipped inputs, degrees, rule strengths and sums.
SUGENO_BLOCK = 128
#: Fewer points than this go point by point (_sugeno_points): the same bits, a lower fixed cost
#: (measured: the column pass is the faster from 2 points for 21 inputs, from 4 for 2 inputs).
SUGENO_COLUMNS_FROM = 4


#: exp on the column pass (``_gauss_column``): Cody-Waite reduction t = k ln2 + r with
#: |r| <= ln2 / 2 (ln2 split in a high part with trailing zero bits, so k * LN2_HI is exact),
#: exp(r) by its Taylor polynomial of degree 13 (truncation error < 1e-17 relative), times 2^k
#: built in the exponent bits. At most 1 ulp from libm's exp (tests/fuzzy/test_fuzzy_fast_exp.py).
EXP_INV_LN2 = 1.4426950408889634
EXP_LN2_HI = 6.93147180369123816490e-01
EXP_LN2_LO = 1.90821492927058770002e-10
EXP_SHIFT = (
    6755399441055744.0  # 1.5 * 2^52: y = t / ln2 + SHIFT holds round(t / ln2) in its low bits
)
EXP_BIAS = 1023 << 52
EXP_LOW = -708.0  # below, 2^k would be subnormal: those points take libm's exp
EXP_C = tuple(1.0 / math.factorial(n) for n in range(14))


@numba.njit(cache=True, error_model="numpy", fastmath={"contract"})
def _gauss_column(p0, p1, xc, j, deg, row, nb, acc):
    """deg[row, :nb] = gaussmf [sigma c] = exp(-0.5 ((x - c) / sigma)^2) at xc[j, :nb], with
    the vectorised exp above (acc[0] holds y and then 2^k, as float and as its int64 bits, and
    acc[1] the exponent t); an exponent below EXP_LOW (only far in the tails) goes to libm.

    The one function compiled with a fast-math flag, ``contract`` alone (fused multiply-adds):
    the exponent t has no sum to fuse and keeps _mf's bits; in the reduction and the
    polynomial a fused multiply-add only rounds less (k ln2_hi is exact either way). Not
    inlined, so the flag stays on this function's instructions."""
    c2, c3, c4, c5, c6, c7 = EXP_C[2], EXP_C[3], EXP_C[4], EXP_C[5], EXP_C[6], EXP_C[7]
    c8, c9, c10, c11, c12, c13 = EXP_C[8], EXP_C[9], EXP_C[10], EXP_C[11], EXP_C[12], EXP_C[13]
    ya = acc[0]
    yi = ya.view(np.int64)
    ta = acc[1]
    low = 0
    for p in range(nb):
        z = (xc[j, p] - p1) / p0
        t0 = -0.5 * z * z
        ta[p] = t0
        low |= t0 < EXP_LOW
        t = t0 if t0 > EXP_LOW else EXP_LOW
        y = t * EXP_INV_LN2 + EXP_SHIFT
        k = y - EXP_SHIFT
        r = (t - k * EXP_LN2_HI) - k * EXP_LN2_LO
        q = c13 * r + c12
        q = q * r + c11
        q = q * r + c10
        q = q * r + c9
        q = q * r + c8
        q = q * r + c7
        q = q * r + c6
        q = q * r + c5
        q = q * r + c4
        q = q * r + c3
        q = q * r + c2
        q = q * r + 1.0
        deg[row, p] = q * r + 1.0
        ya[p] = y
    for p in range(nb):  # 2^k: k + 1023 in the exponent field (k >= -1021 here)
        yi[p] = (yi[p] << 52) + EXP_BIAS
    for p in range(nb):
        deg[row, p] *= ya[p]
    if low:
        for p in range(nb):
            if ta[p] < EXP_LOW:
                deg[row, p] = math.exp(ta[p])


@numba.njit(cache=True, error_model="numpy", fastmath={"contract"})
def _exp_row(st, k, nb, acc):
    """st[k, :nb] = exp(st[k, :nb]) (arguments <= 0), with _gauss_column's exp: the rule
    strengths of the log-domain pass (_sugeno_block with ``logp``)."""
    c2, c3, c4, c5, c6, c7 = EXP_C[2], EXP_C[3], EXP_C[4], EXP_C[5], EXP_C[6], EXP_C[7]
    c8, c9, c10, c11, c12, c13 = EXP_C[8], EXP_C[9], EXP_C[10], EXP_C[11], EXP_C[12], EXP_C[13]
    ya = acc[0]
    yi = ya.view(np.int64)
    ta = acc[1]
    low = 0
    for p in range(nb):
        t0 = st[k, p]
        ta[p] = t0
        low |= t0 < EXP_LOW
        t = t0 if t0 > EXP_LOW else EXP_LOW
        y = t * EXP_INV_LN2 + EXP_SHIFT
        kk = y - EXP_SHIFT
        r = (t - kk * EXP_LN2_HI) - kk * EXP_LN2_LO
        q = c13 * r + c12
        q = q * r + c11
        q = q * r + c10
        q = q * r + c9
        q = q * r + c8
        q = q * r + c7
        q = q * r + c6
        q = q * r + c5
        q = q * r + c4
        q = q * r + c3
        q = q * r + c2
        q = q * r + 1.0
        st[k, p] = q * r + 1.0
        ya[p] = y
    for p in range(nb):
        yi[p] = (yi[p] << 52) + EXP_BIAS
    for p in range(nb):
        st[k, p] *= ya[p]
    if low:
        for p in range(nb):
            if ta[p] < EXP_LOW:
                st[k, p] = math.exp(ta[p])


#: The log-domain pass (_sugeno_block's ``logp``) splits each exponent t = -(x - c)^2 / (2
#: sigma^2), clamped at LOG_FLOOR (exp is 0 there already), into hi = t rounded to a multiple of
#: 2^-30 (by adding and subtracting LOG_SPLIT = 1.5 * 2^22) and lo = t - hi (both exact): sums
#: of up to LOG_MAX_INPUTS his are exact, the los sum to less than 1e-5 with errors near 1e-21.
LOG_FLOOR = -1000.0
LOG_SPLIT = 6291456.0
LOG_MAX_INPUTS = 4000


@numba.njit(cache=True, inline="always", error_model="numpy")
def _log_strengths(st, k, deg, ia, rb, n_in, nb, lo):
    """st[k, :nb] = the exact sum of the his of the rule's clauses' exponents and lo[:nb] the sum
    of their los (deg row r + 1 holds a gaussmf's hi, row r its lo; the and-constant's rows
    hold 0), in clause order: the and-prod strength is exp(st) (1 + lo + lo^2 / 2)."""
    _sum_rows(st[k], deg, ia, rb, n_in, nb, 1)
    _sum_rows(lo, deg, ia, rb, n_in, nb, 0)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sum_rows(acc, deg, ia, rb, n_in, nb, shift):
    """acc[:nb] = the sum over the rule's clauses of deg[row + shift, :nb], eight rows a pass
    (one array written and eight read a loop: few enough for the compiler's overlap checks, so
    the loop vectorises)."""
    r = ia[rb] + shift
    for p in range(nb):
        acc[p] = deg[r, p]
    j = 1
    while j + 7 < n_in:
        r1, r2, r3, r4 = ia[rb + j], ia[rb + j + 1], ia[rb + j + 2], ia[rb + j + 3]
        r5, r6, r7, r8 = ia[rb + j + 4], ia[rb + j + 5], ia[rb + j + 6], ia[rb + j + 7]
        r1, r2, r3, r4 = r1 + shift, r2 + shift, r3 + shift, r4 + shift
        r5, r6, r7, r8 = r5 + shift, r6 + shift, r7 + shift, r8 + shift
        for p in range(nb):
            acc[p] += ((deg[r1, p] + deg[r2, p]) + (deg[r3, p] + deg[r4, p])) + (
                (deg[r5, p] + deg[r6, p]) + (deg[r7, p] + deg[r8, p])
            )
        j += 8
    while j < n_in:
        r = ia[rb + j] + shift
        for p in range(nb):
            acc[p] += deg[r, p]
        j += 1


@numba.njit(cache=True, inline="always", error_model="numpy")
def _mf_column(kind, p0, p1, p2, p3, xc, j, deg, row, nb, acc):
    """deg[row, :nb] = degree of MF (kind, p) at xc[j, :nb]: the formulas of _mf and _mf_any,
    the common smooth kinds written out so that their loop has no kind dispatch; gaussmf with
    the column pass's vectorised exp (_gauss_column: within 1 ulp of _mf's libm exp)."""
    if kind == 2:  # gaussmf [sigma c]
        _gauss_column(p0, p1, xc, j, deg, row, nb, acc)
    elif kind == 3:  # gbellmf [a b c], as in _mf
        for p in range(nb):
            deg[row, p] = 1.0 / (1.0 + abs((xc[j, p] - p2) / p0) ** (2.0 * p1))
    else:
        for p in range(nb):
            deg[row, p] = _mf_any(kind, p0, p1, p2, p3, xc[j, p])


@numba.njit(cache=True, inline="always", error_model="numpy")
def _fire_column(op, st, k, deg, row, nb):
    """st[k, :nb] = the connective op of it and deg[row, :nb], point by point (the combination
    of _fire_other)."""
    if op == 0:
        for p in range(nb):
            a = st[k, p]
            b = deg[row, p]
            st[k, p] = a if a < b else b
    elif op == 1:
        for p in range(nb):
            st[k, p] *= deg[row, p]
    elif op == 2:
        for p in range(nb):
            a = st[k, p]
            b = deg[row, p]
            st[k, p] = a if a > b else b
    elif op == 3:
        for p in range(nb):
            a = st[k, p]
            b = deg[row, p]
            st[k, p] = a + b - a * b
    elif op < OP_SNORM0:
        for p in range(nb):
            st[k, p] = _tnorm(op - OP_TNORM0, st[k, p], deg[row, p])
    else:
        for p in range(nb):
            st[k, p] = _snorm(op - OP_SNORM0, st[k, p], deg[row, p])


@numba.njit(cache=True, inline="always", error_model="numpy")
def _rule_at(ia, k, n_piv):
    """The k-th rule in the order _fire_rows lists them: the pivot lists, then the dense rest."""
    return ia[ia[H_PIV_RULES] + k] if k < n_piv else ia[ia[H_DENSE] + k - n_piv]


@numba.njit(cache=True, error_model="numpy")
def _sugeno_block(x, i0, nb, out, fd, ia, xc, deg, st, acc, logp):
    """Rows i0 .. i0 + nb - 1 of a Sugeno FIS, column by column (see evaluate_sugeno), with the
    block's clipped inputs xc (n_in, B), degree slots deg (2 n_mf + 2, B: "is" and "is not" of
    every MF, then the constants 1 and 0), rule strengths st (n_rules, B, in firing order) and
    acc (4, B: a rule's output z, the largest strength, the two sums). Returns 0, or -2 - i for
    the first row i whose output is not finite (the rows before it are written).

    ``logp`` (every MF a gaussmf, every rule and-prod, no hedge, no negation): a gaussmf's two
    slots hold its exponent t split into hi and lo (LOG_SPLIT), and a rule's strength is
    exp(sum of hi) (1 + L + L^2 / 2), L the sum of lo: one exp per rule and point instead of
    one per MF and point, equal to the product of the clauses' exp(t) to a few units in the
    last place (tests/fuzzy/test_fuzzy_sugeno_columns.py: outputs within 1e-12 relative)."""
    n_in = ia[H_N_IN]
    n_out = ia[H_N_OUT]
    n_mf = ia[H_N_MF]
    mf_start = ia[H_MF_START]
    mf_kind = ia[H_MF_KIND]
    mf_par = ia[H_F_MF_PAR]
    in_range = ia[H_F_IN_RANGE]
    hedged = ia[H_HEDGED] == 1
    has_not = ia[H_HAS_NOT] == 1
    clip = ia[H_CLIP] == 1
    for j in range(n_in):  # 1. fuzzify (as _fuzzify_row), one input column at a time
        lo = fd[in_range + 2 * j]
        hi = fd[in_range + 2 * j + 1]
        for p in range(nb):
            v = x[i0 + p, j]
            if clip:
                v = lo if v < lo else (hi if v > hi else v)
            xc[j, p] = v
        if logp:  # the exponent only (_mf's z and t, no exp), split into hi and lo
            for m in range(ia[mf_start + j], ia[mf_start + j + 1]):
                q = mf_par + 4 * m
                s0 = fd[q]
                c0 = fd[q + 1]
                for p in range(nb):
                    z = (xc[j, p] - c0) / s0
                    t = -0.5 * z * z
                    t = t if t > LOG_FLOOR else LOG_FLOOR
                    h = (t + LOG_SPLIT) - LOG_SPLIT
                    deg[2 * m + 1, p] = h
                    deg[2 * m, p] = t - h
            continue
        for m in range(ia[mf_start + j], ia[mf_start + j + 1]):
            q = mf_par + 4 * m
            _mf_column(
                ia[mf_kind + m], fd[q], fd[q + 1], fd[q + 2], fd[q + 3], xc, j, deg, 2 * m, nb, acc
            )
            if hedged:
                e = fd[ia[H_F_HEDGE] + m]
                if e != 1.0:
                    for p in range(nb):
                        deg[2 * m, p] = deg[2 * m, p] ** e
            if has_not:  # the slot of "is not" (read only by a negated clause)
                for p in range(nb):
                    deg[2 * m + 1, p] = 1.0 - deg[2 * m, p]
    ant = ia[H_ANT]
    conn = ia[H_CONN]
    wgt = ia[H_F_WEIGHT]
    n_piv = ia[ia[H_PIV_START] + n_mf]
    n_order = n_piv + ia[H_N_DENSE]
    for k in range(n_order):  # 2. every rule's strength, in the order _fire_rows lists them
        r = _rule_at(ia, k, n_piv)
        op = ia[conn + r]
        rb = ant + r * n_in
        if logp:
            lo = acc[2]
            _log_strengths(st, k, deg, ia, rb, n_in, nb, lo)
            _exp_row(st, k, nb, acc)
            w = fd[wgt + r]
            for p in range(nb):
                e = lo[p]
                st[k, p] = st[k, p] * (1.0 + e * (1.0 + 0.5 * e)) * w
            continue
        row = ia[rb]
        for p in range(nb):
            st[k, p] = deg[row, p]
        j = 1
        if op == 1:  # and-prod (MATLAB's Sugeno default): eight, then four clauses a pass
            while j + 7 < n_in:
                r1 = ia[rb + j]
                r2 = ia[rb + j + 1]
                r3 = ia[rb + j + 2]
                r4 = ia[rb + j + 3]
                r5 = ia[rb + j + 4]
                r6 = ia[rb + j + 5]
                r7 = ia[rb + j + 6]
                r8 = ia[rb + j + 7]
                for p in range(nb):
                    st[k, p] = (
                        st[k, p]
                        * deg[r1, p]
                        * deg[r2, p]
                        * deg[r3, p]
                        * deg[r4, p]
                        * deg[r5, p]
                        * deg[r6, p]
                        * deg[r7, p]
                        * deg[r8, p]
                    )
                j += 8
            while j + 3 < n_in:
                r1 = ia[rb + j]
                r2 = ia[rb + j + 1]
                r3 = ia[rb + j + 2]
                r4 = ia[rb + j + 3]
                for p in range(nb):
                    st[k, p] = st[k, p] * deg[r1, p] * deg[r2, p] * deg[r3, p] * deg[r4, p]
                j += 4
        while j < n_in:
            _fire_column(op, st, k, deg, ia[rb + j], nb)
            j += 1
        w = fd[wgt + r]
        for p in range(nb):
            st[k, p] *= w
    cons = ia[H_CONS]
    coef = ia[H_F_SUG_COEF]
    wtaver = ia[H_DEFUZZ] == DF_WTAVER
    for o in range(n_out):  # 3. the outputs, as _sugeno: the same sums in the same order
        first = ia[ia[H_SUG_START] + o]
        for p in range(nb):
            acc[1, p] = 0.0
            acc[2, p] = 0.0
            acc[3, p] = 0.0
        for k in range(n_order):
            if ia[cons + _rule_at(ia, k, n_piv) * n_out + o] > 0:
                for p in range(nb):
                    f = st[k, p]
                    g = acc[1, p]
                    acc[1, p] = f if f > g else g
        for k in range(n_order):
            c = ia[cons + _rule_at(ia, k, n_piv) * n_out + o]
            if c <= 0:
                continue
            b = coef + (first + c - 1) * (n_in + 1)
            c0 = fd[b + n_in]
            for p in range(nb):
                acc[0, p] = c0
            j = 0
            while j + 7 < n_in:  # eight, then four terms a pass, added in their order
                c1 = fd[b + j]
                c2 = fd[b + j + 1]
                c3 = fd[b + j + 2]
                c4 = fd[b + j + 3]
                c5 = fd[b + j + 4]
                c6 = fd[b + j + 5]
                c7 = fd[b + j + 6]
                c8 = fd[b + j + 7]
                for p in range(nb):
                    acc[0, p] = (
                        acc[0, p]
                        + c1 * xc[j, p]
                        + c2 * xc[j + 1, p]
                        + c3 * xc[j + 2, p]
                        + c4 * xc[j + 3, p]
                        + c5 * xc[j + 4, p]
                        + c6 * xc[j + 5, p]
                        + c7 * xc[j + 6, p]
                        + c8 * xc[j + 7, p]
                    )
                j += 8
            while j + 3 < n_in:  # four terms a pass, added in their order
                c1 = fd[b + j]
                c2 = fd[b + j + 1]
                c3 = fd[b + j + 2]
                c4 = fd[b + j + 3]
                for p in range(nb):
                    acc[0, p] = (
                        acc[0, p]
                        + c1 * xc[j, p]
                        + c2 * xc[j + 1, p]
                        + c3 * xc[j + 2, p]
                        + c4 * xc[j + 3, p]
                    )
                j += 4
            while j < n_in:
                cj = fd[b + j]
                for p in range(nb):
                    acc[0, p] += cj * xc[j, p]
                j += 1
            for p in range(nb):  # a rule that did not fire (f = 0) is skipped, as in _sugeno
                f = st[k, p]
                wn = f / acc[1, p]
                a = acc[2, p] + wn * acc[0, p]
                e = acc[3, p] + wn
                acc[2, p] = a if f > 0.0 else acc[2, p]
                acc[3, p] = e if f > 0.0 else acc[3, p]
        default = fd[ia[H_F_DEFAULT] + o]
        for p in range(nb):
            g = acc[1, p]
            if g <= 0.0:
                y = default
            elif wtaver:
                y = acc[2, p] / acc[3, p]
            else:
                y = acc[2, p] * g
            out[(i0 + p) * n_out + o] = y
    for p in range(nb):  # never hand out NaN or inf: report the first such row
        for o in range(n_out):
            y = out[(i0 + p) * n_out + o]
            if not (y - y == 0.0):
                return -2 - (i0 + p)
    return 0


@numba.njit(cache=True, error_model="numpy")
def _sugeno_points(x, out, fd, ia):
    """The Sugeno branch of evaluate_general, point by point: cheaper than a block below
    SUGENO_COLUMNS_FROM points (a block's fixed cost is a loop set-up per clause)."""
    n_out = ia[H_N_OUT]
    k_max = ia[H_K_MAX]
    w_deg = ia[H_W_BASE]
    w_fire = w_deg + 2 * ia[H_N_MF] + 2
    w_x = w_fire + 2 * ia[H_N_RULES] + 3 * k_max + ia[H_MAX_CAND] + 4 * ia[H_MAX_PIECES]
    w_x += ia[H_N_SAMPLES]  # the same offsets as evaluate_general
    for i in range(x.shape[0]):
        _fuzzify_row(x, i, fd, ia, w_deg, w_x)
        nf = _fire_rows(fd, ia, w_deg, w_fire)
        for o in range(n_out):
            y = _sugeno(o, fd, ia, fd, w_x, w_fire, nf)
            if not (y - y == 0.0):
                return -2 - i
            out[i * n_out + o] = y
    return 0


@numba.njit(cache=True, inline="always", error_model="numpy")
def _first_nonfinite_row(x, n, n_in):
    """1 + the first row of x with a NaN or an infinity, else 0: rows in blocks of
    SUGENO_BLOCK, each block's test a branch-free reduction (it vectorises), then a scan of a
    block that holds one."""
    for i0 in range(0, n, SUGENO_BLOCK):
        i1 = min(n, i0 + SUGENO_BLOCK)
        bad = False
        for i in range(i0, i1):
            for j in range(n_in):
                v = x[i, j]
                bad |= not (v - v == 0.0)
        if bad:
            for i in range(i0, i1):
                for j in range(n_in):
                    v = x[i, j]
                    if not (v - v == 0.0):
                        return 1 + i
    return 0


@numba.njit(cache=True, error_model="numpy")
def evaluate_sugeno(x, out, fd, ia):
    """:func:`evaluate_general` for a Sugeno system, column by column: blocks of SUGENO_BLOCK
    points, each input's membership functions evaluated over the block, the rule strengths
    combined column by column, then each rule's linear output over the block. Every sum and
    product is the one the point-by-point path forms, in the same order, so the outputs are the
    same bit for bit (tests/fuzzy/test_fuzzy_sugeno_columns.py); the loops over points are what
    the compiler vectorises. The block scratch is the end of fd's scratch region (views of it;
    nothing is allocated).

    Fewer than SUGENO_COLUMNS_FROM points go point by point, as in evaluate_general.
    Returns as :func:`evaluate_general` (-2 - i: the output of row i overflowed; the rows before
    it are written, and so may be the rest of its block).
    """
    n_in = ia[H_N_IN]
    n = x.shape[0]
    if x.shape[1] != n_in or out.size != n * ia[H_N_OUT]:
        return -1
    bad = _first_nonfinite_row(x, n, n_in)  # every input checked before any work
    if bad:
        return bad
    if n < SUGENO_COLUMNS_FROM:
        return _sugeno_points(x, out, fd, ia)
    B = SUGENO_BLOCK
    n_slots = 2 * ia[H_N_MF] + 2
    n_rules = ia[H_N_RULES]
    w = ia[H_W_SUGENO]
    xc = fd[w : w + n_in * B].reshape((n_in, B))
    w += n_in * B
    deg = fd[w : w + n_slots * B].reshape((n_slots, B))
    w += n_slots * B
    st = fd[w : w + n_rules * B].reshape((n_rules, B))
    w += n_rules * B
    acc = fd[w : w + 4 * B].reshape((4, B))
    for p in range(B):  # the constant slots of unused inputs (and: 1, or: 0)
        deg[n_slots - 2, p] = 1.0
        deg[n_slots - 1, p] = 0.0
    logp = ia[H_HAS_NOT] == 0 and ia[H_HEDGED] == 0 and n_in <= LOG_MAX_INPUTS
    for m in range(ia[H_N_MF]):
        logp &= ia[ia[H_MF_KIND] + m] == 2
    for r in range(n_rules):
        logp &= ia[ia[H_CONN] + r] == AND_PROD
    if logp:  # the and-constant's lo row (its hi row is the 0 of the or-constant)
        for p in range(B):
            deg[n_slots - 2, p] = 0.0
    for i0 in range(0, n, B):
        status = _sugeno_block(x, i0, min(B, n - i0), out, fd, ia, xc, deg, st, acc, logp)
        if status:
            return status
    return 0


_F64_2D = numba.types.Array(numba.float64, 2, "C")
_F64_1D = numba.types.Array(numba.float64, 1, "C")
SIGNATURE = (
    _F64_2D,  # x (n, n_in)
    _F64_1D,  # out (n * n_out)
    _F64_1D,  # fd: constants, then the scratch region
    numba.types.Array(numba.int64, 1, "C", readonly=True),  # ia
)


def kernel_for(ia):
    """The compiled kernel for a packed system (compiled or loaded from the disk cache on first
    use), with compilation then disabled, so a wrong dtype or layout fails at once instead of
    compiling again."""
    if ia[H_TYPE] == 1:
        fn = evaluate_sugeno
    else:
        fn = evaluate_general if ia[H_GENERAL] else evaluate_into
    if not fn.signatures:
        fn.compile(SIGNATURE)
        fn.disable_compile()
    return fn
