"""The benchmark's report, from its summary (:mod:`tdcflc.report.benchmark_summary`, a JSON
mapping: this module reads it only, like the rest of ``report``): the tables at matched TV and at
matched RMS, the integrated gap, each family against plain TDC, the plant's health of the
held-out runs, and the generated verdicts (:func:`verdicts`) that the README's "what survives"
is made of (:func:`readme_section`)."""

from __future__ import annotations

import math
from collections.abc import Mapping

SHORT = {
    "tdc-ivf": "TDC-IVF",
    "tdc-tsm": "TDC-TSM",
    "tdc-flc": "TDC-FLC",
    "tdc-pwl": "TDC-PWL",
    "tdc-asmc": "TDC-ASMC",
    "tdc-pntsm": "TDC-PNTSM",
    "tdc-flc-paper-scales": "paper FIS at the paper's scales",
    "tdc": "TDC",
}
WHAT = {
    "tdc-ivf": "linear in s",
    "tdc-tsm": "terminal sliding",
    "tdc-flc": "fuzzy, tuned",
    "tdc-pwl": "piecewise-linear, the FLC's parameter count",
    "tdc-asmc": "adaptive sliding mode, after Baek et al. 2016",
    "tdc-pntsm": "practical nonsingular terminal sliding mode, after Jin et al. 2009",
}


def _name(c: str) -> str:
    return SHORT.get(c, c)


def _ci(e: Mapping, key: str, digits: int = 3, ci_key: str = "ci") -> str:
    v = e.get(key)
    if v is None:
        return "undefined"
    ci = e.get(ci_key)
    if not ci:
        return f"{v:.{digits}f}"
    return f"{v:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def verdict(e: Mapping, key: str) -> str:
    """ "better", "worse" or "not distinguishable" for a ratio a/b whose interval (both sources)
    lies below 1, above 1, or holds 1; "undefined" without an interval."""
    ci = e.get("ci")
    if e.get(key) is None or not ci:
        return "undefined"
    if ci[1] < 1.0:
        return "better"
    if ci[0] > 1.0:
        return "worse"
    return "not distinguishable"


def _levels(block: Mapping) -> list[float]:
    return sorted({e["tv_ratio"] for e in block["comparison"]["matched_tv"]})


def _pair_entries(block: Mapping, kind: str, a: str, b: str) -> list[Mapping]:
    return [e for e in block["comparison"][kind] if (e["a"], e["b"]) == (a, b)]


def _gap(block: Mapping, a: str, b: str) -> Mapping:
    return next(e for e in block["comparison"]["integrated_gap"] if (e["a"], e["b"]) == (a, b))


def _pairs(summary: Mapping, block: Mapping) -> list[tuple[str, str]]:
    have = {(e["a"], e["b"]) for e in block["comparison"]["integrated_gap"]}
    return [tuple(p) for p in summary["comparisons"] if tuple(p) in have]


def setting_title(block: Mapping) -> str:
    carried = block.get("carried_over_from")
    if carried:
        return f"`{block['setting']}`, designs carried over from `{carried['setting']}`"
    return f"`{block['setting']}`"


def matched_tv_table(summary: Mapping, block: Mapping) -> list[str]:
    """FLC over each family at matched TV, and the integrated gap (both sources' intervals)."""
    lv = _levels(block)
    head = "| a / b | " + " | ".join(f"RMS ratio at {r:g}x TDC's TV" for r in lv)
    lines = [head + " | integrated gap (mean over the common TV range) |",
             "|---" * (len(lv) + 2) + "|"]  # fmt: skip
    for a, b in _pairs(summary, block):
        cells = [f"{_ci(e, 'rms_ratio')} {_mark(verdict(e, 'rms_ratio'))}".strip()
                 for e in _pair_entries(block, "matched_tv", a, b)]  # fmt: skip
        g = _gap(block, a, b)
        rng = g.get("tv_range_ratio")
        span = f" over {rng[0]:.2f}-{rng[1]:.2f}x" if rng else ""
        cells.append(f"{_ci(g, 'gap_ratio')}{span} {_mark(verdict(g, 'gap_ratio'))}".strip())
        lines.append(f"| {_name(a)} / {_name(b)} | " + " | ".join(cells) + " |")
    return lines


def _mark(v: str) -> str:
    return {"better": "(a better)", "worse": "(a worse)", "not distinguishable": "(=)"}.get(v, "")


def _width(ci) -> float | None:
    return None if not ci else math.log(ci[1] / ci[0]) / 2.0


_DOUBT = (
    "What the tuning repeats add to the doubt (half-widths of the RMS-ratio intervals, "
    "seed-only / seeds and repeats): the design's uncertainty at the repeats' budget."
)


def doubt_table(summary: Mapping, block: Mapping) -> list[str]:
    """What the tuning repeats add to the doubt: each interval's half-width in log ratio (about
    the relative half-width), seed-only against seeds and repeats."""
    lv = _levels(block)
    lines = ["| a / b | " + " | ".join(f"{r:g}x: seeds / + repeats" for r in lv)
             + " | integrated gap |", "|---" * (len(lv) + 2) + "|"]  # fmt: skip

    def cell(e):
        a, b = _width(e.get("ci_seeds_only")), _width(e.get("ci"))
        return "-" if a is None or b is None else f"±{100 * a:.1f} % / ±{100 * b:.1f} %"

    for a, b in _pairs(summary, block):
        cells = [cell(e) for e in _pair_entries(block, "matched_tv", a, b)]
        cells.append(cell(_gap(block, a, b)))
        lines.append(f"| {_name(a)} / {_name(b)} | " + " | ".join(cells) + " |")
    return lines


def matched_rms_table(summary: Mapping, block: Mapping) -> list[str]:
    lv = _levels(block)
    lines = ["| a / b | " + " | ".join(f"TV a needs for b's RMS at {r:g}x" for r in lv) + " |",
             "|---" * (len(lv) + 1) + "|"]  # fmt: skip
    for a, b in _pairs(summary, block):
        cells = [_ci(e, "tv_ratio_needed") for e in _pair_entries(block, "matched_rms", a, b)]
        lines.append(f"| {_name(a)} / {_name(b)} | " + " | ".join(cells) + " |")
    return lines


def vs_tdc_table(block: Mapping) -> list[str]:
    lv = _levels(block)
    lines = ["| family / TDC | " + " | ".join(f"{r:g}x TV" for r in lv) + " |",
             "|---" * (len(lv) + 1) + "|"]  # fmt: skip
    fams = list(dict.fromkeys(e["family"] for e in block["comparison"]["vs_tdc"]))
    for c in fams:
        cells = [_ci(e, "rms_ratio") for e in block["comparison"]["vs_tdc"] if e["family"] == c]
        lines.append(f"| {_name(c)} ({WHAT.get(c, '')}) | " + " | ".join(cells) + " |")
    for c, e in block.get("untuned", {}).items():
        lines.append(
            f"| {_name(c)} (one design, TV {e['tv_ratio']:.2f}x) | "
            f"{e['ratio_geometric_mean']:.3f} [{e['ci'][0]:.3f}, {e['ci'][1]:.3f}] at its own "
            "TV |" + " |" * (len(lv) - 1)
        )
    return lines


def _h(h: Mapping | None, *keys, stat: str = "mean") -> float | None:
    for k in keys:
        if not isinstance(h, Mapping):
            return None
        h = h.get(k)
    return h.get(stat) if isinstance(h, Mapping) else None


def _f(v, fmt: str = ".3f") -> str:
    return "-" if v is None else format(v, fmt)


def health_table(block: Mapping, joint: str | None = None) -> list[str]:
    """The plant's health of the held-out runs per controller (mean, and the worst run)."""
    health = block.get("health") or {}
    if not health:
        return ["(no plant-health figures: the store of these runs was not read)"]
    lines = [
        "| controller | runs | stance foot loaded (>= 25 % weight), mean / worst run | both feet "
        "loaded in double support | swing foot touching | clearance / plan, mean / worst | "
        "servo-held joints' worst RMS [mrad] | ankle: friction sticks / reversals (reference) |"
        " failed targets |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c, h in health.items():
        j = joint or next(iter((h.get("joints") or {}) or [None]))
        failed = h.get("failed_targets") or {}
        fail = ", ".join(f"{k} {v}" for k, v in failed.items()) or "none"
        lines.append(
            f"| {_name(c)} | {h.get('n_runs', '-')} | "
            f"{_f(_h(h, 'stance_loaded_fraction'))} / {_f(_h(h, 'stance_loaded_fraction', stat='min'))} | "  # noqa: E501
            f"{_f(_h(h, 'double_loaded_fraction'))} | {_f(_h(h, 'swing_contact_fraction'))} | "
            f"{_f(_h(h, 'clearance_fraction'))} / {_f(_h(h, 'clearance_fraction', stat='min'))} | "
            f"{_f(_scale(_h(h, 'servo_rms_max_rad')), '.2f')} | "
            f"{_f(_h(h, 'joints', j, 'stick_fraction'))} / "
            f"{_f(_h(h, 'joints', j, 'reversal_rate'), '.4f')} "
            f"({_f(_h(h, 'joints', j, 'reference_reversal_rate'), '.4f')}) | {fail} |"
        )
    return lines


def _failed(block: Mapping) -> str:
    n = [f"{_name(c)} {k}" for c, k in block["failed_designs"].items() if k]
    return ", ".join(n) or "none"


def _scale(v):
    return None if v is None else 1e3 * v


def verdicts(summary: Mapping) -> list[str]:
    """One generated sentence per comparison and setting: where a's RMS at matched TV is
    better, worse or not distinguishable from b's (95 % intervals over held-out seeds and
    tuning repeats), and the integrated gap's verdict."""
    out = []
    for block in summary["settings"]:
        where = "" if not block.get("carried_over_from") else f" under `{block['setting']}`"
        for a, b in _pairs(summary, block):
            by = {}
            for e in _pair_entries(block, "matched_tv", a, b):
                by.setdefault(verdict(e, "rms_ratio"), []).append(f"{e['tv_ratio']:g}x")
            g = _gap(block, a, b)
            parts = [f"{v} at {', '.join(x)}" for v, x in by.items()]
            out.append(
                f"{_name(a)} against {_name(b)}{where}: {'; '.join(parts)} TDC's TV; over the "
                f"whole range {verdict(g, 'gap_ratio')} ({_ci(g, 'gap_ratio')})."
            )
    return out


def plainly(summary: Mapping) -> str:
    """One generated sentence for the main setting: against which families the first family of
    the comparisons is better, not distinguishable or worse over the whole TV range (the
    integrated gap), and at the tightest and the loosest TV level."""
    block = summary["settings"][0]
    pairs = _pairs(summary, block)
    if not pairs:
        return ""
    a = pairs[0][0]

    def groups(verdict_of) -> str:
        by: dict[str, list[str]] = {}
        for x, b in pairs:
            if x == a:
                by.setdefault(verdict_of(b), []).append(_name(b))
        order = ("better", "not distinguishable", "worse", "undefined")
        words = {"better": "better than", "not distinguishable": "not distinguishable from",
                 "worse": "worse than", "undefined": "not comparable with"}  # fmt: skip
        return "; ".join(f"{words[v]} {', '.join(by[v])}" for v in order if v in by)

    lv = _levels(block)

    def at(level):
        def f(b):
            e = next(e for e in _pair_entries(block, "matched_tv", a, b) if e["tv_ratio"] == level)
            return verdict(e, "rms_ratio")

        return f

    whole = groups(lambda b: verdict(_gap(block, a, b), "gap_ratio"))
    return (
        f"Plainly: over the whole TV range {_name(a)} is {whole}. At {lv[0]:g}x TDC's TV it is "
        f"{groups(at(lv[0]))}; at {lv[-1]:g}x it is {groups(at(lv[-1]))}."
    )


def markdown(summary: Mapping) -> str:
    """The benchmark report (Markdown) of a summary."""
    lines = [f"# The benchmark: {summary['preset']}", ""]
    lines += [
        "Every family tuned in independent repeats on training seeds only, its dense "
        "training-frontier designs run on held-out seeds, compared at matched torque TV; "
        "intervals 95 %, over the held-out seeds and the tuning repeats (hierarchical "
        "bootstrap), the seed-only interval beside it in the JSON (`ci_seeds_only`). "
        "`(a better)`/`(a worse)`: the interval excludes 1; `(=)`: it holds 1.",
        "",
        "## What survives",
        "",
        plainly(summary),
        "",
    ]
    lines += [f"- {v}" for v in verdicts(summary)]
    for block in summary["settings"]:
        s = block["held_out_seeds"]
        lines += [
            "",
            f"## Setting {setting_title(block)}",
            "",
            f"Held-out seeds {s['first']}-{s['last']} ({s['count']}), {block['repeats']} tuning "
            f"repeats, {block['runs']} runs, wall time "
            f"{sum(block['wall_time_s'].values()) / 60:.1f} min on {block.get('workers')} "
            f"workers; plain TDC {block['tdc']['mean_rms_mrad']:.3f} mrad at TV "
            f"{block['tdc']['mean_tv_nm']:.1f} N m. Designs per repeat: "
            + ", ".join(f"{_name(c)} {n}" for c, n in block["selected_per_repeat"].items())
            + "; failed on held-out seeds: "
            + _failed(block)
            + ".",
        ]
        if block.get("carried_over_from"):
            lines += ["", block["carried_over_from"]["note"] + "."]
        lines += ["", "RMS at matched TV:", "", *matched_tv_table(summary, block)]
        lines += ["", _DOUBT, "", *doubt_table(summary, block)]
        lines += ["", "TV at matched RMS (over b's TV; < 1: a needs less):", ""]
        lines += matched_rms_table(summary, block)
        lines += ["", "Each family against plain TDC (RMS ratio at matched TV):", ""]
        lines += vs_tdc_table(block)
        lines += ["", "The plant on the held-out runs:", "", *health_table(block)]
    lines += ["", f"Regenerate: `{summary.get('command', '')}`", ""]
    return "\n".join(lines)


def readme_section(summary: Mapping) -> str:
    """The README's benchmark section: the main comparison at matched TV, the integrated gap,
    the verdicts, and where the numbers come from."""
    main = summary["settings"][0]
    s = main["held_out_seeds"]
    lines = [
        f"{s['count']} held-out seeds ({s['first']}-{s['last']}), {main['repeats']} tuning "
        f"repeats per family; 95 % intervals over seeds and repeats; RMS ratio a / b at "
        f"matched torque TV (x TDC's):",
        "",
    ]
    for block in summary["settings"]:
        if block is not main:
            title = setting_title(block)
            lines += ["", f"The same designs, the ankle's torque limited ({title}):", ""]
        lines += matched_tv_table(summary, block)
    lines += ["", "What survives (generated from these intervals):", "", plainly(summary), ""]
    lines += [f"- {v}" for v in verdicts(summary)]
    lines += ["", f"The plant on the held-out runs of {setting_title(main)} (means over runs):", ""]
    lines += health_table(main)
    lines += ["", f"From `tdcflc/data/benchmark/paper-ankle.json`, made by `{summary['command']}`."]
    return "\n".join(lines)


def shipped_summary() -> dict | None:
    """The benchmark summary shipped in the package (``tdcflc/data/benchmark/paper-ankle.json``),
    None if this build has none."""
    import json
    from importlib import resources

    from tdcflc.report.benchmark_summary import SHIPPED, check_summary

    f = resources.files("tdcflc") / "data" / "benchmark" / SHIPPED
    if not f.is_file():
        return None
    return dict(check_summary(json.loads(f.read_text()), f"tdcflc/data/benchmark/{SHIPPED}"))


def benchmark_pointer(results: Mapping) -> list[str]:
    """The report's pointer to the shipped benchmark, for a run of the robot and preset it was
    made on (our DARWIN's paper-ankle): its verdicts, and where its tables are."""
    summary = shipped_summary()
    robot = (results.get("robot") or {}).get("name", "darwin")
    if (
        summary is None
        or robot != "darwin"
        or summary["preset"] not in (results.get("experiments") or {})
    ):
        return []
    main = summary["settings"][0]
    s = main["held_out_seeds"]
    return [
        "## The benchmark (shipped with the package)",
        "",
        f"The comparison above uses {len((results.get('frontier') or {}).get('seeds') or [])} "
        "held-out seeds and one tuning of each family. The benchmark (`tdcflc benchmark`) tunes "
        f"every family {main['repeats']} times and runs its designs on {s['count']} other "
        f"held-out seeds ({s['first']}-{s['last']}), with intervals over seeds and tuning "
        "repeats; its summary ships as `tdcflc/data/benchmark/paper-ankle.json` "
        '(tables: docs/study.md, "The benchmark"). What survives:',
        "",
        *(f"- {v}" for v in verdicts(summary)),
        "",
    ]
