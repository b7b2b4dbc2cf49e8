"""The FML reader's system: the knowledge base's variables, the rule base's operators and rules,
and the Mamdani or Sugeno system they make (the format: :mod:`tdcflc.fuzzy.fml_io`)."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from tdcflc.fuzzy import fml_names as N
from tdcflc.fuzzy.fml_parse import (
    Fail,
    Reader,
    children,
    label,
    local,
    modifier,
    number,
)
from tdcflc.fuzzy.mamdani import MamdaniFIS
from tdcflc.fuzzy.operators import Sampling
from tdcflc.fuzzy.rules import Rule
from tdcflc.fuzzy.sugeno import SugenoFIS, SugenoOutputVariable
from tdcflc.fuzzy.variables import InputVariable, OutputVariable, midpoint


def _kb_and_rule_base(root: ET.Element, rd: Reader):
    if local(root.tag) != "fuzzySystem":
        raise Fail(f"the root element is {local(root.tag)!r}, not FML's fuzzySystem")
    kbs, rbs = [], []
    for el in children(root, rd.notes, "fuzzySystem"):
        tag = local(el.tag)
        if tag == "knowledgeBase":
            kbs.append(el)
        elif tag in ("mamdaniRuleBase", "tskRuleBase"):
            rbs.append(el)
        elif tag in N.REFUSED_RULE_BASES:
            raise Fail(f"{tag}: {tag[: -len('RuleBase')].capitalize()} systems are not supported")
        else:
            raise Fail(f"fuzzySystem: {tag} is no FML element here")
    if len(kbs) != 1:
        raise Fail(f"fuzzySystem needs one knowledgeBase, got {len(kbs)}")
    if len(rbs) > 1:
        raise Fail(f"{len(rbs)} rule bases; one per system is supported (merge them)")
    return kbs[0], (rbs[0] if rbs else None)


def _variables(kb: ET.Element, rd: Reader):
    """(inputs, outputs as raw tuples, tsk elements, extension ranges, aggregation)."""
    inputs, fuzzy_out, tsk_out, ranges, agg = [], [], [], {}, None
    for el in children(kb, rd.notes, "knowledgeBase"):
        tag = local(el.tag)
        if el.tag.startswith("{" + N.EXT_NS):
            if tag == "range":
                v = (el.get("variable") or "").strip()
                ranges[v] = (
                    number(el.get("domainleft"), f"range of {v!r}, domainleft"),
                    number(el.get("domainright"), f"range of {v!r}, domainright"),
                )
            elif tag == "aggregation":
                agg = label(N.SNORM_OF | {N.SUM_LABEL: "sum"}, el.get("method"), "", "", tag)
            continue
        if tag == "fuzzyVariable":
            typ = (el.get("type") or "input").strip().lower()
            if typ not in ("input", "output"):
                raise Fail(f"fuzzyVariable {el.get('name')!r}: type={typ!r}; valid: input, output")
            (inputs if typ == "input" else fuzzy_out).append((el, rd.fuzzy_variable(el)))
        elif tag == "tskVariable":
            tsk_out.append(el)
        elif tag in N.REFUSED_VARIABLES:
            raise Fail(f"knowledgeBase: {tag} is not supported")
        else:
            raise Fail(f"knowledgeBase: {tag} is no FML variable")
    if fuzzy_out and tsk_out:
        raise Fail("the outputs mix fuzzyVariable (Mamdani) and tskVariable (TSK)")
    if not inputs or not (fuzzy_out or tsk_out):
        raise Fail("the knowledgeBase needs at least one input and one output variable")
    return inputs, fuzzy_out, tsk_out, ranges, agg


def _default(el: ET.Element, where: str, notes: list[str]) -> float:
    """The output's defaultValue (the schema's default 0 when it is missing)."""
    raw = el.get("defaultValue")
    if raw is None:
        notes.append(f"{where} has no defaultValue: the schema's default 0 is the no-rule output")
        return 0.0
    return number(raw, f"{where}, defaultValue")


def _tsk_range(name, sets, inputs, default, notes):
    """A TSK output's range, which FML cannot hold: the span of its terms' outputs over the
    input ranges and its defaultValue."""
    lo = hi = default
    for _, f in sets:
        c = f.coefficients(len(inputs))
        terms = [(ci * v.range[0], ci * v.range[1]) for ci, v in zip(c, inputs, strict=False)]
        lo = min(lo, c[-1] + sum(min(t) for t in terms))
        hi = max(hi, c[-1] + sum(max(t) for t in terms))
    if not lo < hi:
        lo, hi = lo - 1.0, hi + 1.0
    notes.append(
        f"tskVariable {name!r}: FML holds no range; [{lo!r}, {hi!r}] spans its outputs over the "
        "input ranges and the defaultValue"
    )
    return lo, hi


def _clause(cl: ET.Element, where: str):
    var = term = None
    for c in cl:
        if local(c.tag) == "variable":
            var = (c.text or "").strip()
        elif local(c.tag) == "term":
            term = (c.text or "").strip()
    if not var or not term:
        raise Fail(f"{where}: a clause needs a variable and a term")
    return var, term, modifier(cl.get("modifier"), where)


def _rule(el: ET.Element, k: int, ctx: dict, rd: Reader) -> Rule:
    rname = el.get("name") or str(k)
    where = f"rule {rname!r}"
    n_in = len(ctx["inputs"])
    names = [v.name for v in (*ctx["inputs"], *ctx["outputs"])]
    idx = [0] * len(names)
    hedges = [1.0] * len(names)
    conn = (el.get("connector") or "and").strip().lower()
    if conn not in ("and", "or"):
        raise Fail(f"{where}: connector={conn!r}; valid: and, or")
    attr, table = ("andMethod", N.TNORM_OF) if conn == "and" else ("orMethod", N.SNORM_OF)
    if el.get(attr) is not None:
        own = label(table, el.get(attr), "", attr, where)
        if own != ctx[attr]:
            raise Fail(
                f"{where}: {attr} {el.get(attr)} differs from the rule base's; one per system"
            )
    parts = {local(c.tag): c for c in children(el, rd.notes, where)}
    cons_tag, then_tag = ("tskConsequent", "tskThen") if ctx["tsk"] else ("consequent", "then")
    if "antecedent" not in parts or cons_tag not in parts:
        raise Fail(f"{where}: needs antecedent and {cons_tag}")
    cons = {local(c.tag): c for c in children(parts[cons_tag], rd.notes, where)}
    if set(cons) - {then_tag}:
        raise Fail(f"{where}: {', '.join(sorted(set(cons) - {then_tag}))} parts are not supported")
    if then_tag not in cons:
        raise Fail(f"{where}: {cons_tag} needs {then_tag}")
    clauses = [(cl, True) for cl in parts["antecedent"]] + [(cl, False) for cl in cons[then_tag]]
    for cl, ante in clauses:
        var, term, (neg, p) = _clause(cl, where)
        if var not in names or (names.index(var) < n_in) != ante:
            role = "input" if ante else "output"
            raise Fail(f"{where}: {var!r} is no {role} variable")
        j = names.index(var)
        if idx[j]:
            raise Fail(f"{where}: {var!r} appears twice (one clause per variable)")
        v = (*ctx["inputs"], *ctx["outputs"])[j]
        if ctx["complement"].get((var, term)):
            if p != 1.0:
                raise Fail(f"{where}: a modifier on complemented term {term!r} is not supported")
            neg = not neg
        if ctx["tsk"] and not ante and (neg or p != 1.0):
            raise Fail(f"{where}: a TSK consequent takes no modifier")
        idx[j] = (-1 if neg else 1) * (v.index(term) + 1)
        hedges[j] = p
    w = 1.0 if el.get("weight") is None else number(el.get("weight"), f"{where}, weight")
    return Rule(
        antecedent=tuple(idx[:n_in]),
        consequent=tuple(idx[n_in:]),
        weight=w,
        connective=conn,
        hedges=tuple(hedges) if any(h != 1.0 for h in hedges) else (),
    )


def build_system(root: ET.Element, rd: Reader, sampling: Sampling, clip_inputs: bool):
    """The Mamdani or Sugeno system of an FML document's root element."""
    kb, rb = _kb_and_rule_base(root, rd)
    name = (root.get("name") or "").strip() or "fis"
    raw_in, fuzzy_out, tsk_out, ranges, agg = _variables(kb, rd)
    tsk = bool(tsk_out)
    complement = {}
    inputs = []
    for _, (vname, rng, sets, comp) in raw_in:
        inputs.append(InputVariable(name=vname, range=rng, sets=sets))
        complement |= {(vname, t): True for t in comp}
    outputs, accus, methods = [], set(), set()
    if tsk:
        for el in tsk_out:
            vname, sets = rd.tsk_variable(el, len(inputs))
            where = f"tskVariable {vname!r}"
            d = _default(el, where, rd.notes)
            rng = ranges.get(vname) or _tsk_range(vname, sets, inputs, d, rd.notes)
            d = None if d == midpoint(*rng) else d
            outputs.append(SugenoOutputVariable(name=vname, range=rng, sets=sets, default=d))
            methods.add(label(N.COMBINATION_OF, el.get("combination"), "WA", "combination", where))
    else:
        for el, (vname, rng, sets, comp) in fuzzy_out:
            where = f"fuzzyVariable {vname!r}"
            d = _default(el, where, rd.notes)
            d = None if d == midpoint(*rng) else d
            outputs.append(OutputVariable(name=vname, range=rng, sets=sets, default=d))
            complement |= {(vname, t): True for t in comp}
            accus.add(
                label(
                    N.SNORM_OF | {N.SUM_LABEL: "sum"},
                    el.get("accumulation"),
                    "MAX",
                    "accumulation",
                    where,
                )
            )
            methods.add(label(N.DEFUZZ_OF, el.get("defuzzifier"), "COG", "defuzzifier", where))
    if len(accus) > 1 or len(methods) > 1:
        raise Fail("the outputs differ in accumulation or defuzzifier; one each per system")
    want = "tskRuleBase" if tsk else "mamdaniRuleBase"
    if rb is not None and local(rb.tag) != want:
        raise Fail(f"{local(rb.tag)} does not fit {'TSK' if tsk else 'Mamdani'} outputs ({want})")
    rbw = local(rb.tag) if rb is not None else want
    att = rb.attrib if rb is not None else {}
    ops = {
        "andMethod": label(N.TNORM_OF, att.get("andMethod"), "MIN", "andMethod", rbw),
        "orMethod": label(N.SNORM_OF, att.get("orMethod"), "MAX", "orMethod", rbw),
        "activation": label(N.TNORM_OF, att.get("activationMethod"), "MIN", "activation", rbw),
    }
    ctx = {**ops, "inputs": inputs, "outputs": outputs, "tsk": tsk, "complement": complement}
    rule_tag = "tskRule" if tsk else "rule"
    rules = []
    for k, el in enumerate(children(rb, rd.notes, rbw) if rb is not None else [], 1):
        if local(el.tag) != rule_tag:
            raise Fail(f"{rbw}: {local(el.tag)} is no {rule_tag}")
        rules.append(_rule(el, k, ctx, rd))
    if not rules:
        rd.notes.append("no rules: the system loads for inspection and conversion, not evaluation")
    system = dict(
        name=name,
        inputs=tuple(inputs),
        outputs=tuple(outputs),
        rules=tuple(rules),
        and_method=ops["andMethod"],
        or_method=ops["orMethod"],
        implication=ops["activation"],
        defuzzification=methods.pop(),
        clip_inputs=clip_inputs,
    )
    if tsk:
        return SugenoFIS(**system, aggregation=agg or "sum")
    return MamdaniFIS(**system, aggregation=accus.pop(), sampling=sampling)


__all__ = ["build_system"]
