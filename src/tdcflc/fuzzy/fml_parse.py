"""The FML reader's parts: safe XML parsing, numbers, labels, terms and shapes, modifiers
(the format and its mapping: :mod:`tdcflc.fuzzy.fml_io`; the rules and the system:
:mod:`tdcflc.fuzzy.fml_rules`)."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

from tdcflc.errors import FileFormatError
from tdcflc.fuzzy import fml_names as N
from tdcflc.fuzzy.fcl_terms import mf_from_term
from tdcflc.fuzzy.membership import KINDS, make_mf
from tdcflc.fuzzy.sugeno import make_output_function

_FLOAT = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_DECLARATION = re.compile(r"<!\s*(DOCTYPE|ENTITY)", re.IGNORECASE)


class Fail(Exception):
    """A refusal inside the reader; ``fml_from_text`` prefixes the source."""


def local(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _ns(tag) -> str:
    return tag[1:].split("}", 1)[0] if isinstance(tag, str) and tag.startswith("{") else ""


def parse_xml(text: str, source: str) -> ET.Element:
    """The root element of ``text``; FileFormatError for a DOCTYPE / ENTITY declaration (never
    expanded) or text that is not well-formed XML (the message gives line and column)."""
    m = _DECLARATION.search(text)
    if m:
        line = text.count("\n", 0, m.start()) + 1
        raise FileFormatError(
            f"{source}, line {line}: a {m.group(1).upper()} declaration is refused (FML needs "
            "none; entities are never expanded)"
        )
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:
        line, col = exc.position
        msg = str(exc).split(":")[0]
        raise FileFormatError(f"{source}, line {line}, column {col + 1}: not XML ({msg})") from None


def number(value, where: str) -> float:
    text = (value or "").strip()
    if not _FLOAT.fullmatch(text):
        raise Fail(f"{where}: expected a finite number (xs:float), got {text[:40]!r}")
    v = float(text)
    if not math.isfinite(v):
        raise Fail(f"{where}: {text[:40]!r} is beyond float64")
    return v


def children(el: ET.Element, notes: list[str], where: str) -> list[ET.Element]:
    """The children in FML's namespace (or none); other namespaces' elements are skipped with
    a note, except this package's extension elements."""
    out = []
    for c in el:
        ns = _ns(c.tag)
        if not isinstance(c.tag, str):
            continue  # a comment or processing instruction
        if ns in ("", N.FML_NS, N.EXT_NS):
            out.append(c)
        else:
            notes.append(f"{where}: element {local(c.tag)} of namespace {ns} ignored")
    return out


def name_of(el: ET.Element, what: str) -> str:
    name = (el.get("name") or "").strip()
    if not name:
        raise Fail(f"{what} without a name attribute")
    return name


def flag(el: ET.Element, attr: str, where: str) -> bool:
    v = (el.get(attr) or "false").strip().lower()
    if v not in ("true", "false"):
        raise Fail(f"{where}: {attr}={v!r}; valid: true, false")
    return v == "true"


def label(table: dict, value, default: str, what: str, where: str) -> str:
    v = (value or default).strip()
    key = v if v.startswith("custom_") else v.upper()
    if key not in table:
        raise Fail(f"{where}: {what} {v!r} is not supported; valid: {', '.join(table)}")
    return table[key]


class Reader:
    def __init__(self, source: str, notes: list[str]):
        self.source = source
        self.notes = notes

    # ------------------------------------------------------------------ terms
    def shape(self, term: ET.Element, where: str, domain: tuple[float, float]):
        kids = children(term, self.notes, where)
        if len(kids) != 1:
            raise Fail(f"{where}: a fuzzyTerm holds exactly one shape, got {len(kids)}")
        el = kids[0]
        tag = local(el.tag)
        if tag in N.REFUSED_SHAPES:
            raise Fail(f"{where}: {tag} is refused: {N.REFUSED_SHAPES[tag]}")

        def params(n):
            return [
                number(el.get(f"param{k}"), f"{where}, {tag} param{k}") for k in range(1, n + 1)
            ]

        if tag in N.SHAPES:
            kind, n = N.SHAPES[tag]
            p = params(n)
            mf = make_mf(kind, p[::-1] if kind == "gaussmf" else p, where=where, zero_width=True)
        elif tag == "rectangularShape":
            a, b = params(2)
            mf = make_mf("trapmf", (a, a, b, b), where=where, zero_width=True)
        elif tag == "singletonShape":
            (p,) = params(1)
            mf = make_mf("trimf", (p, p, p), where=where, zero_width=True)
        elif tag in ("rightGaussianShape", "leftGaussianShape"):
            c, s = params(2)
            lo, hi = domain
            right = tag == "rightGaussianShape"
            p = (s, c, s, max(c, hi)) if right else (s, min(c, lo), s, c)
            mf = make_mf("gauss2mf", p, where=where)
            self.notes.append(
                f"{where}: {tag} read as gauss2mf {list(p)}: the same on the domain "
                f"[{lo!r}, {hi!r}] (1 on its {'right' if right else 'left'} side)"
            )
        elif tag == "pointSetShape":
            method = (el.get("interpolationMethod") or "linear").strip()
            if method != "linear":
                raise Fail(f"{where}: pointSetShape with {method} interpolation is not supported")
            pts = [
                (number(p.get("x"), f"{where}, point x"), number(p.get("y"), f"{where}, point y"))
                for p in children(el, self.notes, where)
                if local(p.tag) == "point"
            ]
            if not pts:
                raise Fail(f"{where}: pointSetShape without points")
            mf = mf_from_term("points", pts, where)
        elif tag == "customShape":
            label = (el.get("name") or "").strip()
            kind = label.removeprefix("custom_")
            values = [
                number(p.get("value"), f"{where}, {label} parameter")
                for p in children(el, self.notes, where)
                if local(p.tag) == "parameter"
            ]
            if not label.startswith("custom_") or kind not in KINDS:
                raise Fail(
                    f"{where}: customShape {label!r} is unknown to this reader (it reads "
                    "custom_<a MATLAB kind>: " + ", ".join(KINDS) + ")"
                )
            mf = make_mf(kind, values, where=where, zero_width=True)
        else:
            raise Fail(f"{where}: {tag} is no FML shape")
        if getattr(mf, "zero_width", False):
            self.notes.append(f"{where} has zero width: MATLAB's spike (1 at that point only)")
        return mf

    def fuzzy_variable(self, el: ET.Element):
        name = name_of(el, "fuzzyVariable")
        where = f"fuzzyVariable {name!r}"
        lo = number(el.get("domainleft"), f"{where}, domainleft")
        hi = number(el.get("domainright"), f"{where}, domainright")
        sets, complements = [], {}
        for t in children(el, self.notes, where):
            if local(t.tag) != "fuzzyTerm":
                raise Fail(f"{where}: {local(t.tag)} is no fuzzyTerm")
            tname = name_of(t, f"{where}, fuzzyTerm")
            tw = f"{where}, fuzzyTerm {tname!r}"
            sets.append((tname, self.shape(t, tw, (lo, hi))))
            if flag(t, "complement", tw):
                complements[tname] = True
                self.notes.append(f"{tw}: complement read as a negated clause in each rule")
        return name, (lo, hi), sets, complements

    def tsk_variable(self, el: ET.Element, n_inputs: int):
        name = name_of(el, "tskVariable")
        where = f"tskVariable {name!r}"
        sets = []
        for t in children(el, self.notes, where):
            if local(t.tag) != "tskTerm":
                raise Fail(f"{where}: {local(t.tag)} is no tskTerm")
            tname = name_of(t, f"{where}, tskTerm")
            tw = f"{where}, tskTerm {tname!r}"
            order = (t.get("order") or "").strip()
            vals = [
                number(v.text, f"{tw}, tskValue")
                for v in children(t, self.notes, tw)
                if local(v.tag) == "tskValue"
            ]
            if order == "0" and len(vals) == 1:
                sets.append((tname, make_output_function("constant", vals, where=tw)))
            elif order == "1" and vals:
                coefs = [*vals[1:], vals[0]]  # FML c0 c1 .. cn -> MATLAB c1 .. cn c0
                f = make_output_function("linear", coefs, where=tw, n_inputs=n_inputs)
                sets.append((tname, f))
            else:
                raise Fail(
                    f"{tw}: order={order!r} with {len(vals)} tskValue; valid: order 0 with one "
                    f"value, order 1 with {n_inputs + 1} (c0 c1 ... cn)"
                )
        return name, sets


def modifier(text, where: str) -> tuple[bool, float]:
    """(negated, exponent) of a clause's modifier."""
    m = (text or "").strip()
    if not m:
        return False, 1.0
    if m == "not":
        return True, 1.0
    if m in N.POWER_OF:
        return False, N.POWER_OF[m]
    neg = m.startswith(N.CUSTOM_NOT)
    rest = m.removeprefix(N.CUSTOM_NOT) if neg else m.removeprefix("custom_")
    if neg and rest in N.POWER_OF:
        return True, N.POWER_OF[rest]
    if (neg or m.startswith(N.CUSTOM_POWER)) and rest.startswith("power_"):
        p = number(rest.removeprefix("power_"), f"{where}, modifier {m}")
        if p > 0:
            return neg, p
    if m in N.REFUSED_MODIFIERS:
        raise Fail(f"{where}: modifier {m!r} is not a power of the membership; not supported")
    raise Fail(
        f"{where}: modifier {m!r} is not supported; valid: not, {', '.join(N.POWER_OF)}, "
        "custom_power_<p>, custom_not_<modifier>"
    )
