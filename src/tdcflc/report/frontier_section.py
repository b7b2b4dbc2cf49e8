"""The report's section on the corrections along their whole accuracy/chattering trade-off: the
held-out frontiers and the paired comparisons at matched torque TV (results.json ``frontier``,
written by :func:`tdcflc.study.heldout.evaluate_heldout`; plain dicts here, no simulation)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from tdcflc.report._mdformat import _DASH, _code, _float, _num, _table
from tdcflc.report.style import label as registry_label


def comparisons(results: Mapping[str, Any]) -> list[tuple[str, str]]:
    """The (a, b) pairs compared at matched TV: the study's declaration in results.json
    (``study.comparisons``), else every ``a/b`` the frontier's levels hold, in their order."""
    study = results.get("study")
    declared = study.get("comparisons") if isinstance(study, Mapping) else None
    if isinstance(declared, list):
        return [(str(a), str(b)) for a, b in declared]
    seen: list[tuple[str, str]] = []
    for lv in (results.get("frontier") or {}).get("levels") or []:
        for key in lv.get("comparisons") or {}:
            pair = tuple(key.split("/", 1))
            if len(pair) == 2 and pair not in seen:
                seen.append(pair)
    return seen


def _ci(cmp: Mapping | None, digits: int = 3) -> str:
    if not isinstance(cmp, Mapping) or cmp.get("ratio_geometric_mean") is None:
        return _DASH
    g = _num(cmp["ratio_geometric_mean"], digits)
    ci = cmp.get("ci")
    if not ci:
        return g
    return f"{g} [{_num(ci[0], digits)}, {_num(ci[1], digits)}]"


def _seeds(cmp: Mapping | None) -> str:
    if not isinstance(cmp, Mapping) or cmp.get("n_seeds") is None:
        return ""
    return f" ({cmp.get('a_better_seeds', '?')}/{cmp['n_seeds']})"


def verdict(cmps: Sequence[Mapping]) -> str:
    """ "better" / "worse" when every level's 95 % interval of FLC / other lies below / above 1,
    "mixed" when some levels differ either way, "no significant difference" otherwise."""
    lo = [c.get("ci") is not None and c["ci"][1] < 1.0 for c in cmps]
    hi = [c.get("ci") is not None and c["ci"][0] > 1.0 for c in cmps]
    if cmps and all(lo):
        return "better"
    if cmps and all(hi):
        return "worse"
    if any(lo) or any(hi):
        return "mixed"
    return "no significant difference"


def frontier_section(results: Mapping[str, Any]) -> list[str]:
    """The section, or a line saying the comparison was not run."""
    out = ["## The corrections at matched chattering (held-out frontier)", ""]
    fr = results.get("frontier")
    if not isinstance(fr, Mapping) or not fr.get("levels"):
        return [*out, "Not run in this run (see the messages).", ""]
    seeds = fr.get("seeds") or []
    pairs = comparisons(results)
    families = list(dict.fromkeys([*(c for pair in pairs for c in pair), *fr.get("families", {})]))
    names = (results.get("study") or {}).get("display_names") or {}

    def label(name: str) -> str:
        return str(names.get(name) or registry_label(name))

    tdc = fr.get("tdc") or {}
    tdc_rms_mrad = 1e3 * (_float(tdc.get("mean_rms_rad")) or 0.0)
    out += [
        "Each correction family (TDC-IVF, TDC-TSM and the TDC-FLC with its membership functions "
        "and rules tuned) was designed by the same PSO budget on training seeds "
        f"{', '.join(map(str, fr.get('training_seeds') or [])) or _DASH} (`tdcflc tune`; "
        f"`{fr.get('design_file_command') or 'tdcflc tune paper-ankle'}`). Its frontier designs "
        f"were run on the {len(seeds)} held-out seeds; here each family's held-out frontier is "
        "interpolated at the same torque total variation (linear in TV, geometric in RMS, per "
        "seed) and the families are compared paired by seed: the geometric mean of the per-seed "
        "RMS ratios with its 95 % t-interval (over the held-out seeds only, the designs fixed: "
        "`uncertainty_sources`), and in brackets the seeds on which the first "
        f"family is better. TDC on these seeds: RMS {_num(tdc_rms_mrad)} "
        f"mrad, TV {_num(tdc.get('mean_tv_nm'))} N m. `pareto_frontier.png` shows the frontiers.",
        "",
    ]
    rows = []
    for lv in fr["levels"]:
        cmps = lv.get("comparisons") or {}
        vs = lv.get("vs_tdc") or {}
        row = [f"{_num(lv.get('tv_ratio'))}x"]
        for a, b in pairs:
            c = cmps.get(f"{a}/{b}")
            row.append(_ci(c) + _seeds(c) if c else "outside a frontier")
        for fam in families:
            row.append(_ci(vs.get(fam)))
        rows.append(row)
    header = [
        "TV / TDC's",
        *(f"{label(a)} / {label(b)}" for a, b in pairs),
        *(f"{label(fam)} / {label('tdc')}" for fam in families),
    ]
    out += _table(header, rows)
    out += ["Verdicts (at every TV level where all three frontiers reach):", ""]
    for a, b in pairs:
        cmps = [
            lv["comparisons"][f"{a}/{b}"]
            for lv in fr["levels"]
            if (lv.get("comparisons") or {}).get(f"{a}/{b}")
        ]
        v = verdict(cmps) if cmps else "not measured (no TV level inside every frontier)"
        out.append(f"- {_code(a)} against {_code(b)}: **{v}**.")
    out.append("")
    fam_rows = []
    for fam, f in (fr.get("families") or {}).items():
        pts = ", ".join(
            f"({_num(d.get('tv_ratio'))}, {_num(d.get('rms_ratio'))})"
            for d in f.get("frontier", [])
        )
        fam_rows.append((_code(fam), len(f.get("designs", [])), pts or _DASH))
    out += [
        "Held-out frontier points (TV / TDC's, RMS / TDC's):",
        "",
        *_table(["family", "designs run", "frontier"], fam_rows),
    ]
    return out
