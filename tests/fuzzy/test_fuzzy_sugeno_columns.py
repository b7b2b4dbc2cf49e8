"""The column-wise Sugeno kernel (``kernel.evaluate_sugeno``, what every Sugeno system runs on)
against the point-by-point one it replaced (the Sugeno branch of ``kernel.evaluate_general``),
on random wide systems (every membership function kind, negated and hedged clauses, and/or
rules, weights, Octave's norms, several outputs, constant and linear output functions, both
defuzzifiers, inputs outside the ranges with and without clipping) and on every Sugeno system
shipped as a fixture. The column pass forms every product and sum in the order of the point
path, so a system without gaussmf gives the same bits; gaussmf's exp is the column pass's own
(``kernel._gauss_column``, within 1 ulp of libm's), so a system with one agrees to 1e-12 of the
output's magnitude."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from tdcflc.fuzzy import InputVariable, Rule, make_mf
from tdcflc.fuzzy import kernel as K
from tdcflc.fuzzy.mf_base import KINDS
from tdcflc.fuzzy.operators import AND_METHODS, OR_METHODS
from tdcflc.fuzzy.packing import pack, with_scratch
from tdcflc.fuzzy.sugeno import SugenoFIS, SugenoOutputVariable, constant, linear
from tdcflc.fuzzy.systems import load_system

FIXTURES = Path(__file__).parent / "fixtures"
#: sizes around the point-by-point cut and the block
SIZES = tuple(
    sorted(
        {1, 2, 200}
        | {K.SUGENO_COLUMNS_FROM + d for d in (-1, 0, 1)}
        | {K.SUGENO_BLOCK + d for d in (-1, 0, 1)}
    )
)


def _params(kind: str, rng: np.random.Generator) -> list[float]:
    """Valid MATLAB parameters of ``kind`` on the range [-1, 1]."""
    c = float(rng.uniform(-1, 1))
    if kind in ("trimf", "trapmf", "pimf"):
        n = 3 if kind == "trimf" else 4
        v = np.sort(rng.uniform(-1.2, 1.2, n))
        v[-1] += 0.05  # a non-zero width
        return [float(a) for a in v]
    if kind == "gaussmf":
        return [float(rng.uniform(0.2, 0.6)), c]
    if kind == "gbellmf":
        return [float(rng.uniform(0.2, 0.8)), float(rng.uniform(1, 3)), c]
    if kind == "sigmf":
        return [float(rng.choice([-1, 1]) * rng.uniform(2, 8)), c]
    if kind == "gauss2mf":
        return [float(rng.uniform(0.1, 0.4)), c - 0.1, float(rng.uniform(0.1, 0.4)), c + 0.1]
    if kind in ("dsigmf", "psigmf"):
        return [float(rng.uniform(3, 9)), c - 0.3, float(rng.uniform(3, 9)), c + 0.3]
    v = np.sort(rng.uniform(-1, 1, 2))  # zmf, smf, linsmf, linzmf
    return [float(v[0]), float(v[1]) + 0.05]


def random_sugeno(rng: np.random.Generator, *, n_in: int, n_rules: int, **options) -> SugenoFIS:
    """A random Sugeno system whose rules use most inputs (``options``: SugenoFIS fields)."""
    inputs = tuple(
        InputVariable(
            name=f"x{j}",
            range=(-1.0, 1.0),
            sets=[
                (f"s{k}", make_mf(kind, _params(kind, rng)))
                for k, kind in enumerate(rng.choice(KINDS, int(rng.integers(2, 5))))
            ],
        )
        for j in range(n_in)
    )
    n_out = int(rng.integers(1, 3))
    outputs = tuple(
        SugenoOutputVariable(
            name=f"y{o}",
            range=(-10.0, 10.0),
            sets=[
                (
                    f"f{k}",
                    constant(float(rng.uniform(-5, 5)))
                    if rng.random() < 0.3
                    else linear(*rng.uniform(-2, 2, n_in + 1)),
                )
                for k in range(int(rng.integers(1, 6)))
            ],
        )
        for o in range(n_out)
    )
    rules = []
    for _ in range(n_rules):
        ant = [int(rng.integers(1, len(inputs[0].sets) + 1))]
        for var in inputs[1:]:
            a = int(rng.integers(1, len(var.sets) + 1)) if rng.random() < 0.85 else 0
            ant.append(-a if rng.random() < 0.1 else a)
        cons = [int(rng.integers(0, len(v.sets) + 1)) for v in outputs]
        o = int(rng.integers(0, n_out))
        cons[o] = int(rng.integers(1, len(outputs[o].sets) + 1))
        hedges = ()
        if rng.random() < 0.2:
            hedges = tuple(float(rng.choice([1.0, 0.5, 2.0, 3.0])) for _ in ant) + (1.0,) * n_out
        rules.append(
            Rule(
                antecedent=tuple(ant),
                consequent=tuple(cons),
                weight=float(rng.choice([1.0, 1.0, 0.5, rng.uniform(0, 1), 0.0])),
                connective="or" if rng.random() < 0.25 else "and",
                hedges=hedges,
            )
        )
    return SugenoFIS(inputs=inputs, outputs=outputs, rules=tuple(rules), **options)


def points(fis, rng: np.random.Generator, n: int) -> np.ndarray:
    """n points over the input ranges widened by 20%, a quarter of the coordinates set to the
    inputs' membership function parameters (breakpoints: degrees of exactly 0 and 1)."""
    lo = np.array([v.range[0] for v in fis.inputs])
    hi = np.array([v.range[1] for v in fis.inputs])
    width = hi - lo
    x = rng.uniform(lo - 0.2 * width, hi + 0.2 * width, (n, fis.n_inputs))
    for j, var in enumerate(fis.inputs):
        pars = np.array([p for _, mf in var.sets for p in mf.params])
        hit = rng.random(n) < 0.25
        x[hit, j] = rng.choice(pars, int(hit.sum()))
    return np.ascontiguousarray(x)


def both_paths(fis, x: np.ndarray):
    """(status, out) of the point-by-point and of the column-wise kernel, each with its own
    scratch, ``out`` filled with NaN first."""
    fd, ia, work_size = pack(fis)
    results = []
    for kernel in (K.evaluate_general, K.evaluate_sugeno):
        out = np.full(x.shape[0] * fis.n_outputs, np.nan)
        results.append((kernel(x, out, with_scratch(fd, work_size), ia), out))
    return results


def has_gauss(fis) -> bool:
    return any(mf.kind == "gaussmf" for v in fis.inputs for _, mf in v.sets)


def assert_agree(fis, y_new: np.ndarray, y_old: np.ndarray) -> None:
    """The same bits without gaussmf; with it, within 1e-12 of the outputs' magnitude."""
    if not has_gauss(fis):
        np.testing.assert_array_equal(y_new.view(np.int64), y_old.view(np.int64))
        return
    scale = float(np.max(np.abs(y_old))) if y_old.size else 0.0
    np.testing.assert_allclose(y_new, y_old, rtol=1e-12, atol=1e-12 * scale)


def assert_same_bits(fis, x: np.ndarray) -> None:
    (s_old, y_old), (s_new, y_new) = both_paths(fis, x)
    assert s_new == s_old
    assert s_old == 0
    assert_agree(fis, y_new, y_old)


@pytest.mark.parametrize("seed", range(12))
def test_random_wide_systems_bit_for_bit(seed: int) -> None:
    rng = np.random.default_rng(seed)
    options = {
        "and_method": str(rng.choice(AND_METHODS)) if seed % 3 else "prod",
        "or_method": str(rng.choice(OR_METHODS)) if seed % 3 else "probor",
        "defuzzification": "wtsum" if seed % 2 else "wtaver",
        "clip_inputs": seed % 4 != 3,
    }
    fis = random_sugeno(
        rng, n_in=int(rng.integers(3, 22)), n_rules=int(rng.integers(1, 16)), **options
    )
    x = points(fis, rng, 300)
    for n in SIZES:
        assert_same_bits(fis, np.ascontiguousarray(x[:n]))
    assert_same_bits(fis, x)


def test_evaluate_runs_on_the_column_kernel() -> None:
    fis = random_sugeno(np.random.default_rng(99), n_in=8, n_rules=6)
    assert K.kernel_for(pack(fis)[1]) is K.evaluate_sugeno
    x = points(fis, np.random.default_rng(0), 130)
    (_, y_old), _ = both_paths(fis, x)
    y = np.asarray(fis.evaluate(x)).reshape(-1)
    assert_agree(fis, y, y_old)
    out = np.empty_like(y)
    fis.evaluator()(x, out.reshape(130, -1) if fis.n_outputs > 1 else out)
    np.testing.assert_array_equal(out.view(np.int64), y.view(np.int64))


def _sugeno_fixtures() -> list[Path]:
    paths = sorted([*FIXTURES.rglob("*.fis"), *FIXTURES.rglob("*.fcl")])
    found = []
    for path in paths:
        fis = load_system(str(path)).fis
        if fis.fis_type == "sugeno" and fis.rules:
            found.append(path)
    return found


SUGENO_FIXTURES = _sugeno_fixtures()


def test_the_fixtures_hold_sugeno_systems() -> None:
    assert len(SUGENO_FIXTURES) >= 7


@pytest.mark.parametrize("path", SUGENO_FIXTURES, ids=lambda p: p.name)
@pytest.mark.parametrize("clip", [True, False])
def test_every_sugeno_fixture_bit_for_bit(path: Path, clip: bool) -> None:
    fis = dataclasses.replace(load_system(str(path)).fis, clip_inputs=clip)
    x = points(fis, np.random.default_rng(len(path.name)), 500)
    for n in SIZES:
        assert_same_bits(fis, np.ascontiguousarray(x[:n]))
    assert_same_bits(fis, x)


def test_overflow_names_the_same_row() -> None:
    """An output that overflows (unclipped inputs) is reported at the same row by both; the rows
    before it are written, and equal."""
    var = [
        InputVariable(name=f"x{j}", range=(-1.0, 1.0), sets=[("high", make_mf("smf", [0, 0.5]))])
        for j in range(2)
    ]
    out = SugenoOutputVariable(name="y", range=(-9.0, 9.0), sets=[("f", linear(2.0, 2.0, 0.0))])
    fis = SugenoFIS(
        inputs=tuple(var),
        outputs=(out,),
        rules=(Rule(antecedent=(1, 1), consequent=(1,)),),
        clip_inputs=False,
    )
    x = points(fis, np.random.default_rng(1), 150)
    x[100] = 1.7e308
    (s_old, y_old), (s_new, y_new) = both_paths(fis, x)
    assert s_old == -2 - 100
    assert s_new == s_old
    assert_agree(fis, y_new[:100], y_old[:100])


def test_non_finite_input_writes_nothing() -> None:
    fis = random_sugeno(np.random.default_rng(6), n_in=5, n_rules=3)
    x = points(fis, np.random.default_rng(2), 100)
    x[70, 2] = np.nan
    (s_old, _), (s_new, y_new) = both_paths(fis, x)
    assert s_old == s_new == 71
    assert np.isnan(y_new).all()


@pytest.mark.parametrize("seed", range(6))
def test_gaussmf_and_prod_systems_take_the_log_pass_within_1e_12_relative(seed: int) -> None:
    """Every MF a gaussmf, every rule and-prod: one exp per rule (kernel._sugeno_block's
    ``logp``), against the point path's product of libm exps, to 1e-12 relative with the file's
    floor of 1e-12 of the outputs' magnitude (an output near 0 from cancellation: one point of
    2000 here differs by 2.2e-12 of itself, 2.8e-16 absolute); unused inputs, weights, inputs
    outside the ranges. The benchmark's system: within 1.9e-13 of each output, no floor."""
    rng = np.random.default_rng(100 + seed)
    n_in = int(rng.integers(2, 30))
    inputs = tuple(
        InputVariable(
            name=f"x{j}",
            range=(-1.0, 1.0),
            sets=[(f"s{k}", make_mf("gaussmf", (float(rng.uniform(0.05, 0.8)), c)))
                  for k, c in enumerate(rng.uniform(-1, 1, 3))],
        )
        for j in range(n_in)
    )  # fmt: skip
    n_rules = int(rng.integers(1, 16))
    funcs = [(f"f{r}", linear(*rng.uniform(-1, 1, n_in + 1))) for r in range(n_rules)]
    used = rng.random((n_rules, n_in)) > 0.2  # some inputs unused (the and-constant)
    used[:, 0] = True
    rules = tuple(
        Rule(
            antecedent=tuple(int(v) for v in rng.integers(1, 4, n_in) * used[r]),
            consequent=(r + 1,),
            weight=float(rng.uniform(0.2, 1.0)),
        )
        for r in range(n_rules)
    )
    fis = SugenoFIS(
        inputs=inputs,
        outputs=(SugenoOutputVariable(name="y", range=(-40.0, 40.0), sets=funcs),),
        rules=rules,
        clip_inputs=seed % 2 == 0,
    )
    x = np.ascontiguousarray(rng.uniform(-1.5, 1.5, (2000, n_in)))
    (s_old, y_old), (s_new, y_new) = both_paths(fis, x)
    assert s_old == s_new == 0
    assert_agree(fis, y_new, y_old)
