"""Independent references for the fuzzy tests: random FIS, scikit-fuzzy and MATLAB-formula paths.

Nothing here uses tdcflc's evaluation code: memberships come from scikit-fuzzy (or from the
MATLAB formulas written out below), operators from numpy.
"""

from __future__ import annotations

import numpy as np

from tdcflc.fuzzy import InputVariable, MamdaniFIS, OutputVariable, Rule, trapmf, trimf


def random_pl_sets(rng: np.random.Generator, lo: float, hi: float, n: int, *, vertical_ok: bool):
    """n random triangles/trapezoids on [lo, hi]; shoulders (a == b) only at the range ends
    unless ``vertical_ok`` (then anywhere)."""
    sets = []
    for k in range(n):
        kind = rng.choice(["tri", "trap"])
        centre = lo + (hi - lo) * (k + rng.uniform(0.1, 0.9)) / n
        width = (hi - lo) * rng.uniform(0.15, 0.8)
        if kind == "tri":
            a, c = centre - width * rng.uniform(0.2, 1.0), centre + width * rng.uniform(0.2, 1.0)
            pts = [a, centre, c]
        else:
            pts = sorted(centre + width * rng.uniform(-1.0, 1.0, 4))
        if k == 0 and kind == "trap" and rng.uniform() < 0.5:  # left shoulder
            pts = [lo, lo, max(pts[2], lo + 0.01), max(pts[3], lo + 0.02)]
        if k == n - 1 and kind == "trap" and rng.uniform() < 0.5:  # right shoulder
            pts = [min(pts[0], hi - 0.02), min(pts[1], hi - 0.01), hi, hi]
        if vertical_ok and kind == "trap" and rng.uniform() < 0.2:
            pts[1] = pts[0]
        mf = trimf(*pts) if len(pts) == 3 else trapmf(*pts)
        sets.append((f"S{k}", mf))
    return sets


def random_fis(rng: np.random.Generator, **operators) -> MamdaniFIS:
    """A random Mamdani FIS: 1-3 inputs, 2-5 sets each, 1 output with 2-5 sets, 2-12 rules."""
    n_in = int(rng.integers(1, 4))
    inputs = []
    for i in range(n_in):
        lo = float(np.round(rng.uniform(-2, 0), 3))
        hi = float(np.round(lo + rng.uniform(0.5, 3), 3))
        sets = random_pl_sets(rng, lo, hi, int(rng.integers(2, 6)), vertical_ok=False)
        inputs.append(InputVariable(name=f"x{i}", range=(lo, hi), sets=sets))
    lo = float(np.round(rng.uniform(-1, 1), 3))
    hi = float(np.round(lo + rng.uniform(0.5, 2), 3))
    out = OutputVariable(
        name="y",
        range=(lo, hi),
        sets=random_pl_sets(rng, lo, hi, int(rng.integers(2, 6)), vertical_ok=True),
    )
    rules = []
    for _ in range(int(rng.integers(2, 13))):
        ante = [int(rng.integers(0, len(v.sets) + 1)) for v in inputs]
        if not any(ante):
            ante[0] = 1
        if rng.uniform() < 0.15:  # a negated clause
            j = int(np.flatnonzero(ante)[0])
            ante[j] = -ante[j]
        rules.append(
            Rule(
                antecedent=tuple(ante),
                consequent=(int(rng.integers(1, len(out.sets) + 1)),),
                weight=float(rng.choice([1.0, 1.0, rng.uniform(0.2, 1.0)])),
                connective="and" if rng.uniform() < 0.7 else "or",
            )
        )
    return MamdaniFIS(inputs=tuple(inputs), outputs=(out,), rules=tuple(rules), **operators)


def universe(var, n: int) -> np.ndarray:
    """A sampled universe for scikit-fuzzy that contains every breakpoint of ``var``."""
    lo, hi = var.range
    pts = np.array([p for _, mf in var.sets for p in mf.params])
    eps = 1e-10 * (hi - lo)  # both sides of a vertical edge, so sampling does not ramp it
    pts = np.concatenate([pts, pts - eps, pts + eps])
    pts = pts[(pts >= lo) & (pts <= hi)]
    return np.unique(np.concatenate([np.linspace(lo, hi, n), pts]))


def sk_mf(u: np.ndarray, mf) -> np.ndarray:
    """A trimf/trapmf set sampled on universe ``u`` by scikit-fuzzy."""
    import skfuzzy as fuzz

    p = list(mf.params)
    return fuzz.trimf(u, p) if mf.kind == "trimf" else fuzz.trapmf(u, p)


def skfuzzy_control(fis: MamdaniFIS, universes, **consequent_kw):
    """A two-input, one-output AND-rule FIS (like the paper's) rebuilt as a scikit-fuzzy
    ``ControlSystem`` on the given sampled universes (err, derr, u)."""
    from skfuzzy import control as ctrl

    (ev, dv), (uv,) = fis.inputs, fis.outputs
    err = ctrl.Antecedent(universes[0], ev.name)
    derr = ctrl.Antecedent(universes[1], dv.name)
    u = ctrl.Consequent(universes[2], uv.name, **consequent_kw)
    for var, ant in ((ev, err), (dv, derr), (uv, u)):
        for name, m in var.sets:
            ant[name] = sk_mf(ant.universe, m)
    rules = [
        ctrl.Rule(
            err[ev.sets[r.antecedent[0] - 1][0]] & derr[dv.sets[r.antecedent[1] - 1][0]],
            u[uv.sets[r.consequent[0] - 1][0]],
        )
        for r in fis.rules
    ]
    return ctrl.ControlSystem(rules)


def skfuzzy_reference(
    fis: MamdaniFIS, x: np.ndarray, *, n_out: int = 20001, uniform_out: bool = False
) -> np.ndarray:
    """The FIS evaluated with scikit-fuzzy's low-level functions (membership, defuzz).

    ``uniform_out``: a uniform output universe (for mean-of-maximum, which is a sample mean and
    is biased by the extra breakpoint samples); otherwise every breakpoint is a sample."""
    import skfuzzy as fuzz

    x = np.asarray(x, dtype=float)
    in_u = [universe(v, 401) for v in fis.inputs]
    # degrees[j][k]: membership of input j in set k at every point, shape (n_points,)
    deg = [
        [fuzz.interp_membership(u, sk_mf(u, mf), x[:, j]) for _, mf in v.sets]
        for j, (u, v) in enumerate(zip(in_u, fis.inputs, strict=True))
    ]
    out_var = fis.outputs[0]
    yu = np.linspace(*out_var.range, n_out) if uniform_out else universe(out_var, n_out)
    out_mf = [sk_mf(yu, mf) for _, mf in out_var.sets]
    and_f = np.fmin if fis.and_method == "min" else np.multiply
    or_f = np.fmax if fis.or_method == "max" else (lambda a, b: a + b - a * b)
    agg = np.zeros((len(x), yu.size))
    for r in fis.rules:
        vals = []
        for j, a in enumerate(r.antecedent):
            if a:
                d = deg[j][abs(a) - 1]
                vals.append(1.0 - d if a < 0 else d)
        f = vals[0]
        for v in vals[1:]:
            f = and_f(f, v) if r.connective == "and" else or_f(f, v)
        f = (f * r.weight)[:, None]
        mu = out_mf[r.consequent[0] - 1][None, :]
        implied = np.fmin(f, mu) if fis.implication == "min" else f * mu
        if fis.aggregation == "max":
            agg = np.fmax(agg, implied)
        elif fis.aggregation == "sum":
            agg = agg + implied
        else:
            agg = agg + implied - agg * implied
    res = np.empty(len(x))
    for p in range(len(x)):
        if np.trapezoid(agg[p], yu) <= 0.0:
            res[p] = out_var.default_value
        else:
            res[p] = fuzz.defuzz(yu, agg[p], fis.defuzzification)
    return res


# --- MATLAB's formulas, written out independently -----------------------------------------------
def matlab_trimf(x, a, b, c):
    x = np.asarray(x, dtype=float)
    y = np.zeros_like(x)
    if a != b:
        i = (a < x) & (x < b)
        y[i] = (x[i] - a) / (b - a)
    if b != c:
        i = (b < x) & (x < c)
        y[i] = (c - x[i]) / (c - b)
    y[x == b] = 1.0
    return y


def matlab_trapmf(x, a, b, c, d):
    x = np.asarray(x, dtype=float)
    y1 = np.zeros_like(x)
    y2 = np.zeros_like(x)
    y1[x >= b] = 1.0
    if a != b:
        i = (a <= x) & (x < b)
        y1[i] = (x[i] - a) / (b - a)
    y2[x <= c] = 1.0
    if c != d:
        i = (c < x) & (x <= d)
        y2[i] = (d - x[i]) / (d - c)
    return np.minimum(y1, y2)


def matlab_mf(mf, x):
    x = np.asarray(x, dtype=float)
    p = mf.params
    if mf.kind == "trimf":
        return matlab_trimf(x, *p)
    if mf.kind == "trapmf":
        return matlab_trapmf(x, *p)
    if mf.kind == "gaussmf":  # exp(-(x - c)^2 / (2 sigma^2))
        return np.exp(-((x - p[1]) ** 2) / (2 * p[0] ** 2))
    if mf.kind == "gbellmf":  # 1 / (1 + |(x - c) / a|^(2 b))
        return 1 / (1 + np.abs((x - p[2]) / p[0]) ** (2 * p[1]))
    return 1 / (1 + np.exp(-p[0] * (x - p[1])))  # sigmf


def matlab_defuzz(y: np.ndarray, mu: np.ndarray, method: str) -> float:
    """MATLAB's ``defuzz`` on samples (documented semantics: som/lom are the smallest/largest
    maximising sample, not the legacy by-absolute-value pick)."""
    if method == "centroid":
        return float(np.sum(y * mu) / np.sum(mu))
    if method == "bisector":  # first sample where the running sum reaches half the total
        return float(y[np.argmax(np.cumsum(mu) >= 0.5 * np.sum(mu))])
    top = y[mu == mu.max()]
    return float({"mom": np.mean(top), "som": top.min(), "lom": top.max()}[method])


def matlab_evalfis(fis: MamdaniFIS, x: np.ndarray, n_samples: int = 101) -> np.ndarray:
    """MATLAB evalfis (Mamdani, min/max/min/max, the FIS's defuzzification): output range sampled
    at n_samples points, e.g. ``sum(y .* mu) / sum(mu)``; midpoint when sum(mu) == 0. Inputs
    clipped."""
    out_var = fis.outputs[0]
    lo, hi = out_var.range
    y = np.linspace(lo, hi, n_samples)
    out_mu = [matlab_mf(mf, y) for _, mf in out_var.sets]
    res = np.empty(len(x))
    for p, point in enumerate(x):
        agg = np.zeros(n_samples)
        for r in fis.rules:
            vals = []
            for j, a in enumerate(r.antecedent):
                if a:
                    v = np.clip(point[j], *fis.inputs[j].range)
                    d = float(matlab_mf(fis.inputs[j].sets[abs(a) - 1][1], np.array([v]))[0])
                    vals.append(1.0 - d if a < 0 else d)
            f = min(vals) if r.connective == "and" else max(vals)
            agg = np.maximum(agg, np.minimum(f * r.weight, out_mu[r.consequent[0] - 1]))
        total = agg.sum()
        res[p] = matlab_defuzz(y, agg, fis.defuzzification) if total > 0 else 0.5 * (lo + hi)
    return res
