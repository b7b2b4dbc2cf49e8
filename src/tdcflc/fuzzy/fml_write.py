"""Writing IEEE 1855 FML: :func:`fml_text` and :func:`write_fml` (the format and its mapping:
:mod:`tdcflc.fuzzy.fml_io`, :mod:`tdcflc.fuzzy.fml_names`).

Every number is written in Python's shortest round-trip form, so ``read_fml(fml_text(f)) == f``
for every system the engine holds. What FML has no name for is written with the schema's
``custom_`` labels (see :mod:`tdcflc.fuzzy.fml_names`); a Sugeno output's range and a Sugeno
system's aggregation (no effect on the result) go into this package's extension elements in
``knowledgeBase``, which the schema allows (``xs:any namespace="##other"``). Names are written
as they are, escaped; a name that XML 1.0 cannot hold (a control character) is refused.
"""

from __future__ import annotations

import re
from pathlib import Path

from tdcflc.errors import ParameterError
from tdcflc.fuzzy import fml_names as N
from tdcflc.fuzzy.fis_io import fmt_number
from tdcflc.fuzzy.mamdani import MamdaniFIS
from tdcflc.fuzzy.sugeno import SugenoFIS
from tdcflc.fuzzy.textfile import write_text_atomic

_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")
_ATTR = {"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "\t": "&#9;", "\n": "&#10;",
         "\r": "&#13;"}  # fmt: skip
_TEXT = {"&": "&amp;", "<": "&lt;", ">": "&gt;", "\r": "&#13;"}


def _checked(s: str, what: str) -> str:
    m = _NOT_XML.search(s)
    if m:
        raise ParameterError(
            f"{what} {s!r} holds {m.group()!r}, which XML 1.0 (and so FML) cannot hold; rename it"
        )
    return s


def _attr(s: str, what: str = "name") -> str:
    return "".join(_ATTR.get(ch, ch) for ch in _checked(s, what))


def _text(s: str, what: str = "name") -> str:
    return "".join(_TEXT.get(ch, ch) for ch in _checked(s, what))


def _shape(mf) -> str:
    kind, p = mf.kind, mf.params
    if kind in N.SHAPE_OF_KIND:
        vals = (p[1], p[0]) if kind == "gaussmf" else p
        attrs = " ".join(f'param{k}="{fmt_number(v)}"' for k, v in enumerate(vals, 1))
        return f"<{N.SHAPE_OF_KIND[kind]} {attrs}/>"
    params = "".join(f'<parameter value="{fmt_number(v)}"/>' for v in p)
    return f'<customShape name="custom_{kind}">{params}</customShape>'


def _modifier(neg: bool, p: float) -> str:
    if p == 1.0:
        return ' modifier="not"' if neg else ""
    name = N.MODIFIER_OF_POWER.get(p, f"power_{fmt_number(p)}")
    if neg:
        return f' modifier="{N.CUSTOM_NOT}{name}"'
    return f' modifier="{name if p in N.MODIFIER_OF_POWER else "custom_" + name}"'


def _clause(var, idx: int, p: float, tag: str = "clause") -> str:
    term = var.sets[abs(idx) - 1][0]
    mod = _modifier(idx < 0, p) if tag == "clause" else ""
    return f"<{tag}{mod}><variable>{_text(var.name)}</variable><term>{_text(term)}</term></{tag}>"


def _variables(fis, tsk: bool) -> list[str]:
    out = []
    n_in = fis.n_inputs
    for k, v in enumerate((*fis.inputs, *fis.outputs)):
        name = _attr(v.name, "variable name")
        if k < n_in or not tsk:
            attrs = f'name="{name}" domainleft="{fmt_number(v.range[0])}" ' + (
                f'domainright="{fmt_number(v.range[1])}" type="input"'
                if k < n_in
                else f'domainright="{fmt_number(v.range[1])}" type="output" accumulation="'
                f'{N.SUM_LABEL if fis.aggregation == "sum" else N.SNORM_FML[fis.aggregation]}" '
                f'defuzzifier="{N.DEFUZZ_FML[fis.defuzzification]}" '
                f'defaultValue="{fmt_number(v.default_value)}"'
            )
            out.append(f"    <fuzzyVariable {attrs}>")
            out += [
                f'      <fuzzyTerm name="{_attr(t, "term name")}">{_shape(mf)}</fuzzyTerm>'
                for t, mf in v.sets
            ]
            out.append("    </fuzzyVariable>")
            continue
        comb = N.COMBINATION_FML[fis.defuzzification]
        out.append(
            f'    <tskVariable name="{name}" type="output" combination="{comb}" '
            f'defaultValue="{fmt_number(v.default_value)}">'
        )
        for t, f in v.sets:
            c = f.coefficients(n_in)
            vals = [c[-1]] if f.kind == "constant" else [c[-1], *c[:-1]]
            values = "".join(f"<tskValue>{fmt_number(x)}</tskValue>" for x in vals)
            order = 0 if f.kind == "constant" else 1
            out.append(
                f'      <tskTerm name="{_attr(t, "term name")}" order="{order}">{values}</tskTerm>'
            )
        out.append("    </tskVariable>")
    if tsk:
        out += [
            f'    <tdc:range variable="{_attr(v.name)}" domainleft="{fmt_number(v.range[0])}" '
            f'domainright="{fmt_number(v.range[1])}"/>'
            for v in fis.outputs
        ]
        agg = N.SUM_LABEL if fis.aggregation == "sum" else N.SNORM_FML[fis.aggregation]
        out.append(f'    <tdc:aggregation method="{agg}"/>')
    return out


def _rules(fis, tsk: bool) -> list[str]:
    n_in = fis.n_inputs
    rule, cons, then, ctag = (
        ("tskRule", "tskConsequent", "tskThen", "tskClause")
        if tsk
        else ("rule", "consequent", "then", "clause")
    )
    out = []
    for k, r in enumerate(fis.rules, 1):
        weight = "" if r.weight == 1.0 else f' weight="{fmt_number(r.weight)}"'
        ante = "".join(
            _clause(fis.inputs[j], a, r.hedge(j)) for j, a in enumerate(r.antecedent) if a
        )
        then_part = "".join(
            _clause(fis.outputs[j], c, r.hedge(n_in + j), ctag)
            for j, c in enumerate(r.consequent)
            if c
        )
        out += [
            f'    <{rule} name="R{k}" connector="{r.connective}"{weight}>',
            f"      <antecedent>{ante}</antecedent>",
            f"      <{cons}><{then}>{then_part}</{then}></{cons}>",
            f"    </{rule}>",
        ]
    return out


def fml_text(fis: MamdaniFIS | SugenoFIS) -> str:
    """The FML (IEEE 1855) text of ``fis``.

    Raises:
        ParameterError: a name holds a character XML 1.0 cannot hold.
    """
    tsk = isinstance(fis, SugenoFIS)
    base = "tskRuleBase" if tsk else "mamdaniRuleBase"
    ops = (
        f'activationMethod="{N.TNORM_FML[fis.implication]}" '
        f'andMethod="{N.TNORM_FML[fis.and_method]}" orMethod="{N.SNORM_FML[fis.or_method]}"'
    )
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- {fis.fis_type} system written by tdcflc -->",
        f'<fuzzySystem xmlns="{N.FML_NS}" xmlns:tdc="{N.EXT_NS}" '
        f'name="{_attr(fis.name, "system name")}">',
        "  <knowledgeBase>",
        *_variables(fis, tsk),
        "  </knowledgeBase>",
        f'  <{base} name="rules" {ops}>',
        *_rules(fis, tsk),
        f"  </{base}>",
        "</fuzzySystem>",
    ]
    return "\n".join(lines) + "\n"


def write_fml(fis: MamdaniFIS | SugenoFIS, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``fis`` as an FML file (atomically; an existing file needs ``overwrite``)."""
    return write_text_atomic(path, fml_text(fis), overwrite=overwrite)


__all__ = ["fml_text", "write_fml"]
