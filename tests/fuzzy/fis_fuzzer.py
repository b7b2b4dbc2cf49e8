"""A seeded mutation fuzzer for the .fis and .fcl readers (and the engine behind them).

``run(n, seed)`` mutates the .fis fixtures (the wild ones too: hedges, negated consequents,
zero-width sets, no rules) and the paper's FIS (truncation, line deletion / duplication / swaps,
byte flips, NaN / inf / huge / subnormal numbers, fractional rule indices, non-UTF-8 bytes, CRLF,
BOMs, UTF-16); ``run_fcl(n, seed)`` does the same to the .fcl fixtures and the paper's FCL, with
FCL's own syntax spliced in (the three comment styles, opened and never closed, parentheses, NOT
groups, AND / OR, FUNCTION expressions, norm names, a second function block); ``run_fml(n, seed)``
the FML texts of the .fis fixtures with XML spliced in (DOCTYPE and ENTITY declarations, entity
references, CDATA, unclosed and foreign elements, the standard's shapes, modifiers, norms and
refused kinds, numbers FML forbids). Each reads every
result, evaluates what was accepted and returns the counts. Anything but the package's
FileFormatError / ParameterError, or a non-finite output, is a failure.

    python tests/fuzzy/fis_fuzzer.py 30000   # the counts docs/fuzzy.md reports
"""

from __future__ import annotations

import codecs
import re
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from tdcflc.errors import FileFormatError, ParameterError
from tdcflc.fuzzy import fis_text, paper_fis
from tdcflc.fuzzy.fcl_io import fcl_from_text, fcl_text
from tdcflc.fuzzy.fis_parse import fis_from_text
from tdcflc.fuzzy.fml_io import fml_from_text, fml_text
from tdcflc.fuzzy.textfile import decode

FIXTURES = Path(__file__).parent / "fixtures"
NUMBERS = [
    b"nan",
    b"NaN",
    b"inf",
    b"-Inf",
    b"1e308",
    b"-1.7976931348623157e308",
    b"1.7e308",
    b"5e-324",
    b"1e-320",
    b"-2.2e-308",
    b"0",
    b"-0",
    b"1e400",
    b"1e-400",
    b"123456789012345678901234567890",
    b"1.30",
    b"-2.05",
    b"0.5",
    b"9.99",
]
_NUM = re.compile(rb"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")


def corpus() -> list[bytes]:
    files = [
        p.read_bytes() for p in sorted([*FIXTURES.glob("*.fis"), *FIXTURES.glob("wild/*.fis")])
    ]
    return [*files, fis_text(paper_fis()).encode(), fis_text(paper_fis("sign-consistent")).encode()]


def fcl_corpus() -> list[bytes]:
    files = [
        p.read_bytes() for p in sorted([*FIXTURES.glob("*.fcl"), *FIXTURES.glob("wild/*.fcl")])
    ]
    return [*files, fcl_text(paper_fis()).encode()]


def fml_corpus() -> list[bytes]:
    texts = [fml_text(fis_from_text(p.read_bytes().decode("utf-8", "replace")).fis)
             for p in sorted([*FIXTURES.glob("*.fis"), *FIXTURES.glob("wild/*.fis")])
             if b"\xe9" not in p.read_bytes()]  # fmt: skip
    return [t.encode() for t in texts] + [fml_text(paper_fis()).encode()]


#: XML and FML spliced into the FML texts by run_fml
FML_PIECES = [
    b"<!DOCTYPE x [<!ENTITY a 'b'>]>", b"<!ENTITY a 'b'>", b"&a;", b"&amp;", b"&#0;", b"&#x1F600;",
    b"<![CDATA[ x ]]>", b"<!-- c -->", b"<?pi x?>", b"<", b">", b"/>", b'"', b"'", b"</rule>",
    b"<other:x xmlns:other='urn:o'/>", b"<unknown/>", b'<piShape param1="0" param2="1"/>',
    b'<rightGaussianShape param1="0" param2="0"/>', b'<singletonShape param1="1e308"/>',
    b'<pointSetShape><point x="0" y="0"/><point x="1" y="1"/></pointSetShape>',
    b'<customShape name="custom_gbellmf"><parameter value="1"/></customShape>',
    b' modifier="very"', b' modifier="custom_power_0"', b' modifier="custom_not_plus"',
    b' modifier="seldom"', b' complement="true"', b' connector="or"', b' weight="2"',
    b' andMethod="NILMIN"', b' orMethod="custom_x"', b' accumulation="custom_sum"',
    b' defuzzifier="LM"', b' order="1"', b"<tskValue>1</tskValue>", b"<else/>",
    b"<tsukamotoRuleBase name='t'/>", b"<mamdaniRuleBase name='m'/>", b"<tskRuleBase name='t'/>",
    b"INF", b"NaN", b"1_0", b" 1e999", b"0x10", b"\xe9", b"\x00",
]  # fmt: skip


def mutate_fml(data: bytes, rng: np.random.Generator) -> tuple[bytes, list[str]]:
    """``mutate`` plus XML / FML pieces spliced into a random place."""
    ops = []
    for _ in range(int(rng.integers(1, 4))):
        if rng.random() < 0.4:
            data, more = mutate(data, rng)
            ops += more
            continue
        piece = FML_PIECES[int(rng.integers(len(FML_PIECES)))]
        i = int(rng.integers(len(data) + 1))
        data = data[:i] + piece + data[i:]
        ops.append(f"splice {piece[:20]!r}")
    return data, ops


def run_fml(n: int, seed: int = 2028) -> Counter:
    """:func:`run` for the FML reader."""
    return run(n, seed, fml=True)


#: FCL syntax spliced into lines by run_fcl
FCL_PIECES = [
    b"(*", b"*)", b"/*", b"*/", b"//", b"(* x *)", b"/* y */", b"(", b")", b"((", b"))",
    b" NOT ", b" AND ", b" OR ", b"NOT (", b"IS NOT", b" WITH 0.5", b";", b":=", b"..",
    b"FUNCTION 1 + 2 * x", b"FUNCTION (service - 1) / 0", b"FUNCTION exp(exp(exp(9)))",
    b"FUNCTION " + b"(" * 80 + b"1" + b")" * 80, b"FUNCTION 2 ^ 5000", b"FUNCTION -",
    b"AND : NIPMIN;", b"OR : DMAX;", b"AND : HAMACHER;", b"OR : EINSTEIN;", b"ACCU : NSUM;",
    b"ACCU : BSUM;", b"ACT : DMIN;", b"METHOD : COGF;", b"RANGE := (5 .. 1);",
    b"RANGE := (0 .. 1e309);", b"TERM t := gauss 0 0;", b"TERM t := (1, 0) (0, 1);",
    b"END_FUNCTION_BLOCK\nFUNCTION_BLOCK b2", b"END_RULEBLOCK\nRULEBLOCK r2",
    b"RULE 9 : IF (a IS b OR NOT (c IS d)) AND e IS f THEN g IS h;", b"\xe9", b"\x00",
]  # fmt: skip


def mutate(data: bytes, rng: np.random.Generator) -> tuple[bytes, list[str]]:
    ops = []
    for _ in range(int(rng.integers(1, 4))):
        op = str(
            rng.choice(
                [
                    "truncate",
                    "delete",
                    "duplicate",
                    "swap",
                    "flip",
                    "number",
                    "number",
                    "number",
                    "latin",
                    "crlf",
                    "bom",
                    "utf16",
                    "insert",
                ]
            )
        )
        ops.append(op)
        lines = data.split(b"\n")
        if op == "truncate":
            data = data[: int(rng.integers(0, len(data) + 1))]
        elif op == "delete" and len(lines) > 1:
            del lines[int(rng.integers(len(lines)))]
            data = b"\n".join(lines)
        elif op == "duplicate":
            i = int(rng.integers(len(lines)))
            lines.insert(i, lines[i])
            data = b"\n".join(lines)
        elif op == "swap" and len(lines) > 1:
            i, j = rng.integers(len(lines), size=2)
            lines[i], lines[j] = lines[j], lines[i]
            data = b"\n".join(lines)
        elif op == "flip" and data:
            b = bytearray(data)
            for _ in range(int(rng.integers(1, 4))):
                b[int(rng.integers(len(b)))] = int(rng.integers(256))
            data = bytes(b)
        elif op == "number":
            spans = [m.span() for m in _NUM.finditer(data)]
            if spans:
                s, e = spans[int(rng.integers(len(spans)))]
                data = data[:s] + NUMBERS[int(rng.integers(len(NUMBERS)))] + data[e:]
        elif op == "latin" and data:
            i = int(rng.integers(len(data)))
            data = data[:i] + bytes([int(rng.choice([0xE9, 0xFF, 0x80, 0xC3, 0x9D]))]) + data[i:]
        elif op == "crlf":
            data = data.replace(b"\n", b"\r\n")
        elif op == "bom":
            data = codecs.BOM_UTF8 + data
        elif op == "utf16":
            data = data.decode("latin-1").encode("utf-16")
        elif op == "insert":
            i = int(rng.integers(len(lines)))
            lines.insert(i, rng.choice([b"[Rules]", b"Foo=1", b"MF9='x':'trimf',[0 1 2]", b"%"]))
            data = b"\n".join(lines)
    return data, ops


def probe_points(fis, rng: np.random.Generator) -> np.ndarray:
    cols = []
    for v in fis.inputs:
        lo, hi = v.range
        cols.append(
            np.concatenate(
                [
                    [lo, hi, lo + 0.5 * (hi - lo)],
                    rng.uniform(lo, hi, 5),
                    [lo - 1.0, hi + 1.0, -1e308, 1e308],
                ]
            )
        )
    return np.column_stack(cols)


def mutate_fcl(data: bytes, rng: np.random.Generator) -> tuple[bytes, list[str]]:
    """``mutate`` plus FCL pieces spliced into a random place of a random line."""
    ops = []
    for _ in range(int(rng.integers(1, 4))):
        if rng.random() < 0.5:
            data, more = mutate(data, rng)
            ops += more
            continue
        piece = FCL_PIECES[int(rng.integers(len(FCL_PIECES)))]
        i = int(rng.integers(len(data) + 1))
        data = data[:i] + piece + data[i:]
        ops.append(f"splice {piece[:20]!r}")
    return data, ops


def run_fcl(n: int, seed: int = 2027) -> Counter:
    """:func:`run` for the FCL reader."""
    return run(n, seed, fcl=True)


def run(n: int, seed: int = 2026, *, fcl: bool = False, fml: bool = False) -> Counter:
    """Counts of outcomes; raises AssertionError on the first failure."""
    rng = np.random.default_rng(seed)
    base = fml_corpus() if fml else fcl_corpus() if fcl else corpus()
    parse = fml_from_text if fml else fcl_from_text if fcl else fis_from_text
    mutator = mutate_fml if fml else mutate_fcl if fcl else mutate
    counts: Counter = Counter()
    for k in range(n):
        data, ops = mutator(base[k % len(base)], rng)
        try:
            text, enc = decode(data, source="<fuzz>")
            fis = parse(text, source="<fuzz>", **({} if fcl else {"encoding": enc})).fis
        except (FileFormatError, ParameterError):
            counts["refused"] += 1
            continue
        except Exception as exc:
            raise AssertionError(f"mutation {k} {ops}: {type(exc).__name__}: {exc}") from exc
        counts["accepted"] += 1
        x = probe_points(fis, rng)
        try:
            y = np.asarray(fis.evaluate(x))
            if not fis.rules:
                raise AssertionError(f"mutation {k} {ops}: a rule-less system evaluated")
        except ParameterError:
            counts["evaluation refused"] += 1
            continue
        except Exception as exc:
            raise AssertionError(f"mutation {k} {ops}: evaluate: {type(exc).__name__}") from exc
        if not np.all(np.isfinite(y)):
            raise AssertionError(f"mutation {k} {ops}: non-finite output {y}")
        counts["evaluated"] += 1
    return counts


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3000
    print(".fis", dict(run(n)))
    print(".fcl", dict(run_fcl(n)))
    print(".fml", dict(run_fml(n)))
