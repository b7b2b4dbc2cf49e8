"""Hostile input: extreme magnitudes, files that are
not text, not regular, too large, and a seeded mutation fuzzer. Only the package's own errors,
never a non-finite output from a system that was accepted. Each reproducer below failed before
the fix (noted beside it)."""

from __future__ import annotations

import gzip
import os
import re
import threading
from pathlib import Path

import numpy as np
import pytest
from fuzzy_reference import random_mf_params

from tdcflc.errors import FileFormatError, ParameterError, TdcflcError
from tdcflc.fuzzy import (
    InputVariable,
    MamdaniFIS,
    OutputVariable,
    Rule,
    fis_text,
    make_mf,
    paper_fis,
    read_fis,
    textfile,
)
from tdcflc.fuzzy.membership import KINDS
from tdcflc.fuzzy.sugeno import SugenoFIS, SugenoOutputVariable, make_output_function

FIXTURES = Path(__file__).parent / "fixtures"


# --- accepted systems never return NaN or inf ----------------------------------------------
def test_subnormal_trimf_edge_in_the_paper_fis_is_exact():
    # before: u = nan at (0.3, -0.1) (a slope 1 / 5e-324 overflowed while packing)
    text = fis_text(paper_fis()).replace(
        "'LOW':'trimf',[0 0.25 0.5]", "'LOW':'trimf',[0 5e-324 0.5]"
    )
    fis = read_fis(text)
    y = fis.evaluate([0.3, -0.1])
    assert np.isfinite(y)
    # LOW's rising edge is now vertical at 0: the same as trimf [0 0 0.5] (to rounding)
    ref = read_fis(
        fis_text(paper_fis()).replace("'LOW':'trimf',[0 0.25 0.5]", "'LOW':'trimf',[0 0 0.5]")
    )
    assert abs(y - ref.evaluate([0.3, -0.1])) < 1e-12


@pytest.mark.parametrize("scale", [1e160, 1e308, 1e-300, 1e-318])
def test_output_universe_scaled_to_extreme_magnitudes_keeps_the_centroid(scale):
    # before: inf at 1e160 and 1e308 (the centroid's moment overflowed)
    head, out = fis_text(paper_fis()).split("[Output1]")
    out_part, rules = out.split("[Rules]")
    scaled = re.sub(
        r"\[([^\]]*)\]",
        lambda m: "[" + " ".join(repr(float(v) * scale) for v in m.group(1).split()) + "]",
        out_part,
    )
    fis = read_fis(head + "[Output1]" + scaled + "[Rules]" + rules)
    x = np.random.default_rng(3).uniform(-1, 1, (200, 2))
    y = fis.evaluate(x)
    assert np.all(np.isfinite(y))
    tol = 1e-12 if scale > 1e-300 else 1e-3  # subnormal parameters keep only a few digits
    np.testing.assert_allclose(y / scale, paper_fis().evaluate(x), rtol=0, atol=tol)


def test_a_range_wider_than_float64_is_refused_naming_it():
    with pytest.raises(ParameterError, match="wider than float64"):
        OutputVariable(name="u", range=(-1e308, 1e308), sets={"a": make_mf("trimf", [-1, 0, 1])})
    with pytest.raises(ParameterError, match="wider than float64"):
        InputVariable(name="x", range=(0, 1), sets={"a": make_mf("trimf", [-1.7e308, 0, 1e308])})


def _random_mf(kind: str, s: float, rng) -> tuple:
    return random_mf_params(kind, -0.9 * s, 0.9 * s, rng)


def _random_system(rng, sugeno: bool):
    """A random system whose variables each have their own magnitude in 1e-320 .. 1.7e308."""

    def scale():
        return float(10.0 ** rng.uniform(-320, 308.23))

    inputs = []
    for j in range(int(rng.integers(1, 3))):
        s = scale()
        kinds = rng.choice(KINDS, size=int(rng.integers(1, 4)))
        sets = [(f"m{k}", make_mf(kind, _random_mf(kind, s, rng))) for k, kind in enumerate(kinds)]
        inputs.append(InputVariable(name=f"x{j}", range=(-s, s), sets=sets))
    s = scale()
    if sugeno:
        n_in = len(inputs)
        funcs = [
            make_output_function("constant", [s * rng.uniform(-1, 1)]),
            make_output_function(
                "linear", [*(s * rng.uniform(-1, 1, n_in)), s * rng.uniform(-1, 1)]
            ),
        ]
        out = SugenoOutputVariable(name="y", range=(-s, s), sets=[("c", funcs[0]), ("l", funcs[1])])
    else:
        kinds = rng.choice(
            ["trimf", "trapmf", "linsmf", "linzmf", "gaussmf", "zmf"],
            size=2,
            p=[0.225, 0.225, 0.225, 0.225, 0.05, 0.05],  # smooth sets are slow to pack
        )
        out = OutputVariable(
            name="y",
            range=(-s, s),
            sets=[
                (f"o{k}", make_mf(kind, _random_mf(kind, s, rng))) for k, kind in enumerate(kinds)
            ],
        )
    rules = [
        Rule(
            antecedent=tuple(int(rng.integers(1, len(v.sets) + 1)) for v in inputs),
            consequent=(int(rng.integers(1, 3)),),
            weight=float(rng.choice([1.0, 10.0 ** rng.uniform(-300, 0)])),
            connective=str(rng.choice(["and", "or"])),
        )
        for _ in range(int(rng.integers(1, 5)))
    ]
    cls = SugenoFIS if sugeno else MamdaniFIS
    return cls(inputs=tuple(inputs), outputs=(out,), rules=tuple(rules))


@pytest.mark.slow
def test_magnitudes_from_1e_320_to_1_7e308_give_finite_outputs_or_a_clear_refusal():
    # before: 335 non-finite outputs, 413 ValueError, 17 ZeroDivisionError in 2,300 systems
    rng = np.random.default_rng(11)
    outcome = {"refused": 0, "finite": 0}
    for k in range(300):
        try:
            fis = _random_system(rng, sugeno=k % 2 == 1)
        except TdcflcError:
            outcome["refused"] += 1
            continue
        cols = []
        for v in fis.inputs:
            lo, hi = v.range
            cols.append(
                np.concatenate([[lo, hi, 0.0], rng.uniform(lo, hi, 20), [-1.7e308, 1.7e308]])
            )
        y = np.asarray(fis.evaluate(np.column_stack(cols)))
        assert np.all(np.isfinite(y)), (k, fis)
        if fis.fis_type == "mamdani":  # a centroid or the default: inside the output range
            lo, hi = fis.outputs[0].range
            assert np.all((lo <= y) & (y <= hi)), (k, y)
        outcome["finite"] += 1
    print(outcome)
    assert outcome["finite"] > 200  # most random systems are fine; the rest were refused clearly


def test_unclipped_inputs_that_overflow_a_linear_output_raise_not_return_inf():
    x = InputVariable(name="x", range=(0, 1), sets={"a": make_mf("linsmf", [0, 1])})
    y = SugenoOutputVariable(
        name="y", range=(0, 1), sets={"l": make_output_function("linear", [1e300, 0])}
    )
    fis = SugenoFIS(inputs=(x,), outputs=(y,), rules=("if x is a then y is l",), clip_inputs=False)
    assert fis.evaluate([0.5]) == 0.5e300
    with pytest.raises(ParameterError, match="overflows float64"):
        fis.evaluate([[0.5], [1e10]])
    ev, out = fis.evaluator(), np.zeros(1)
    with pytest.raises(ParameterError, match="overflows float64"):
        ev(np.array([[1e10]]), out)


def test_a_linear_output_that_can_overflow_on_its_ranges_is_refused():
    x = InputVariable(name="x", range=(0, 1e300), sets={"a": make_mf("linsmf", [0, 1e300])})
    y = SugenoOutputVariable(
        name="y", range=(0, 1), sets={"l": make_output_function("linear", [1e300, 0])}
    )
    with pytest.raises(ParameterError, match="would overflow float64"):
        SugenoFIS(inputs=(x,), outputs=(y,), rules=("if x is a then y is l",))


# --- files that are not what they claim ------------------------------------------------------
def test_non_utf8_files_are_refused_or_decoded_never_a_unicode_error(tmp_path):
    paper = fis_text(paper_fis())
    cases = {
        "gzip.fis": gzip.compress(paper.encode()),  # before: UnicodeDecodeError
        "binary.fis": bytes(range(256)) * 4,
        "utf16.fis": paper.encode("utf-16"),
        "latin.fis": paper.replace("ahn_flc_paper", "ahn_fl\xe9").encode("latin-1"),
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
    for name in ("gzip.fis", "binary.fis"):
        with pytest.raises(FileFormatError, match=r"binary data|neither UTF-8"):
            read_fis(tmp_path / name)
    assert read_fis(tmp_path / "utf16.fis") == paper_fis()
    assert read_fis(tmp_path / "latin.fis").name == "ahn_flé"


def test_dev_zero_and_directories_are_refused_at_once(tmp_path):
    # before: /dev/zero was read until memory ran out
    with pytest.raises(FileFormatError, match=r"a device or socket, not a regular \.fis file"):
        read_fis("/dev/zero")
    with pytest.raises(FileFormatError, match="is a directory"):
        read_fis(tmp_path)


def test_a_fifo_is_refused_without_blocking(tmp_path):
    # before: read_fis on a FIFO blocked forever
    fifo = tmp_path / "pipe.fis"
    os.mkfifo(fifo)
    result = []
    t = threading.Thread(target=lambda: result.append(_error_of(read_fis, fifo)), daemon=True)
    t.start()
    t.join(5.0)
    assert not t.is_alive(), "read_fis blocked on a FIFO"
    assert isinstance(result[0], FileFormatError) and "a FIFO" in str(result[0])


def _error_of(f, *args):
    try:
        f(*args)
    except Exception as exc:
        return exc
    return None


def test_the_size_cap_refuses_large_files(tmp_path, monkeypatch):
    path = tmp_path / "big.fis"
    path.write_text(fis_text(paper_fis()) + "%" * 5000)
    monkeypatch.setattr(textfile, "MAX_TEXT_BYTES", 4096)
    with pytest.raises(FileFormatError, match="larger than 4096 bytes"):
        read_fis(path)


@pytest.mark.slow
def test_a_25m_number_line_gives_a_short_message():
    # before: a 125 MB error message
    text = fis_text(paper_fis()).replace("[-0.75 -0.5 -0.25]", "[" + "1 " * 2_000_000 + "]", 1)
    with pytest.raises(FileFormatError) as info:
        read_fis(text)
    assert len(str(info.value)) < 300
    big_row = fis_text(paper_fis()).replace("1 1, 4 (1) : 1", "1 " * 2_000_000, 1)
    with pytest.raises(FileFormatError) as info:
        read_fis(big_row)
    assert len(str(info.value)) < 400


def test_write_fis_wraps_os_errors_like_read_fis(tmp_path):
    # before: write_fis raised a raw FileNotFoundError / PermissionError
    with pytest.raises(ParameterError, match="does not exist"):
        from tdcflc.fuzzy import write_fis

        write_fis(paper_fis(), tmp_path / "missing" / "p.fis")
    with pytest.raises(TdcflcError):
        write_fis(paper_fis(), "/proc/x.fis")
    path = write_fis(paper_fis(), tmp_path / "p.fis")
    with pytest.raises(
        ParameterError, match="already exists; choose another name, or pass overwrite=True"
    ):
        write_fis(paper_fis(), path)
    assert write_fis(paper_fis("sign-consistent"), path, overwrite=True) == path
    assert read_fis(path) == paper_fis("sign-consistent")
    assert [p.name for p in tmp_path.iterdir()] == ["p.fis"]  # no temporary file left


# --- the mutation fuzzer ----------------------------------------------------------------------
@pytest.mark.slow
def test_mutation_fuzzer_only_package_errors_and_finite_outputs():
    from fis_fuzzer import run

    counts = run(3000, seed=2026)
    assert counts["refused"] + counts["accepted"] == 3000
    assert counts["accepted"] == counts["evaluated"] + counts["evaluation refused"]
    assert counts["accepted"] > 100  # the fuzzer does reach the engine


@pytest.mark.slow
def test_fcl_mutation_fuzzer_only_package_errors_and_finite_outputs():
    from fis_fuzzer import run_fcl

    counts = run_fcl(3000, seed=2027)
    assert counts["refused"] + counts["accepted"] == 3000
    assert counts["accepted"] == counts["evaluated"] + counts["evaluation refused"]
    assert counts["accepted"] > 100  # the new syntax reaches the engine, not only the refusals


@pytest.mark.slow
def test_fml_mutation_fuzzer_only_package_errors_and_finite_outputs():
    from fis_fuzzer import run_fml

    counts = run_fml(3000, seed=2028)
    assert counts["refused"] + counts["accepted"] == 3000
    assert counts["accepted"] == counts["evaluated"] + counts["evaluation refused"]
    assert counts["accepted"] > 100  # mutated FML reaches the engine, not only the refusals
