"""The few lines ``tdcflc reproduce`` ends with: did it reproduce the paper, did anything fall,
is the plant healthy, and where the report is (what a newcomer reads first).

Everything is read from the run's ``results.json`` dict, so the summary and the files can never
disagree. :func:`summary_lines` gives at most about 15 lines; with ``quiet`` only the verdicts
and the path. Colour (green / red verdict words) only when asked, i.e. on a terminal.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from tdcflc.report.frontier_section import verdict
from tdcflc.report.health import missed_targets

GREEN, RED, BOLD, RESET = "\033[32m", "\033[31m", "\033[1m", "\033[0m"

PAPER_SETTING = "mbar-model"
"""The setting the paper comparison quotes (as results.json's ``paper_comparison``)."""


def _num(x: Any, digits: int = 3) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return "—"
    return "—" if not math.isfinite(v) else f"{v:.{digits}g}"


def _mean(stat: Any) -> float | None:
    if isinstance(stat, Mapping):
        stat = stat.get("mean")
    try:
        v = float(stat)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


class _Paint:
    def __init__(self, colour: bool) -> None:
        self.colour = colour

    def good(self, text: str) -> str:
        return f"{GREEN}{text}{RESET}" if self.colour else text

    def bad(self, text: str) -> str:
        return f"{RED}{text}{RESET}" if self.colour else text

    def bold(self, text: str) -> str:
        return f"{BOLD}{text}{RESET}" if self.colour else text

    def verdict(self, ok: bool, yes: str, no: str) -> str:
        return self.good(yes) if ok else self.bad(no)


def paper_lines(results: Mapping[str, Any], paint: _Paint) -> list[str]:
    """The paper's numbers beside ours, with the verdicts."""
    pc = results.get("paper_comparison") or {}
    paper, ours = pc.get("paper") or {}, pc.get("ours") or {}
    if not ours:
        return ["paper's experiment: not run (no paper-ankle results)"]
    tdc, flc = _mean(ours.get("tdc_rms_rad")), _mean(ours.get("tdc_flc_rms_rad"))
    ratio = ours.get("ratio")
    target = paper.get("ratio", 0.323)
    lines = []
    if tdc is None or flc is None or ratio is None:
        lines.append("paper's experiment: TDC / TDC-FLC did not complete every run: no ratio")
    else:
        ok = ratio <= target
        lines.append(
            f"paper's experiment (left ankle): TDC {1e3 * tdc:.3g} -> TDC-FLC {1e3 * flc:.3g} "
            f"mrad, ratio {_num(ratio)} (paper {paper.get('tdc_rms', '?')} -> "
            f"{paper.get('tdc_flc_rms', '?')}, {_num(target)}): "
            + paint.verdict(ok, "reproduced", "not reproduced")
        )
    lines += frontier_lines(results, paint)
    return lines


def matched_tv(results: Mapping[str, Any], pair: str) -> list[tuple[float, Mapping]]:
    """(TV / TDC's, the paired comparison) of ``pair`` ("tdc-flc/tdc-ivf") at every level of
    the held-out frontier where both frontiers reach."""
    out = []
    for lv in (results.get("frontier") or {}).get("levels") or []:
        cmp = (lv.get("comparisons") or {}).get(pair)
        if cmp and cmp.get("ratio_geometric_mean") is not None:
            out.append((float(lv["tv_ratio"]), cmp))
    return out


def frontier_lines(results: Mapping[str, Any], paint: _Paint) -> list[str]:
    """TDC-FLC against TDC-IVF and TDC-TSM at matched chattering (held-out frontier)."""
    lines = []
    fr = results.get("frontier") or {}
    n = len(fr.get("seeds") or [])
    for other in ("tdc-ivf", "tdc-tsm"):
        cmps = matched_tv(results, f"tdc-flc/{other}")
        if not cmps:
            continue
        cells = ", ".join(
            f"{tv:g}x {_num(c['ratio_geometric_mean'])}"
            + (f" [{_num(c['ci'][0])}, {_num(c['ci'][1])}]" if c.get("ci") else "")
            for tv, c in cmps
        )
        v = verdict([c for _, c in cmps])  # the report's reading of the same intervals
        word = {"better": paint.good("FLC better"), "worse": paint.bad("FLC worse")}.get(v, v)
        lines.append(
            f"  TDC-FLC / {other.upper()} RMS at matched torque TV ({n} held-out seeds, 95 % CI): "
            f"{cells}: {word}"
        )
    return lines


def failure_lines(results: Mapping[str, Any], paint: _Paint) -> list[str]:
    """One line per experiment: which (setting, controller) had falls or divergences."""
    out = []
    for name, exp in (results.get("experiments") or {}).items():
        bad = []
        for set_name, st in (exp.get("settings") or {}).items():
            per = []
            for ctrl, c in (st.get("controllers") or {}).items():
                n = int(c.get("n_fell") or 0) + int(c.get("n_diverged") or 0)
                if n:
                    kind = "fell" if c.get("n_fell") else "diverged"
                    per.append(f"{ctrl} {kind} {n}/{c.get('n_runs', '?')}")
            if per:
                bad.append(f"{set_name}: {', '.join(per)}")
        if bad:
            out.append(f"falls/divergences, {name}: {paint.bad('; '.join(bad))}")
        else:
            out.append(f"falls/divergences, {name}: {paint.good('none')}")
    return out


def health_lines(results: Mapping[str, Any], paint: _Paint) -> list[str]:
    """One line per experiment: the settings whose plant misses a target (per controller)."""
    out = []
    for name, exp in (results.get("experiments") or {}).items():
        missed: dict[str, dict[str, list[str]]] = {}
        constant = list((exp.get("plant") or {}).get("constant_reference_joints") or [])
        for set_name, st in (exp.get("settings") or {}).items():
            for ctrl, c in (st.get("controllers") or {}).items():
                for target in missed_targets(c.get("health") or {}, constant):
                    missed.setdefault(set_name, {}).setdefault(target, []).append(ctrl)
        nominal_health = (exp.get("plant") or {}).get("nominal")
        measured = any(
            (c or {}).get("health")
            for st in (exp.get("settings") or {}).values()
            for c in (st.get("controllers") or {}).values()
        )
        if nominal_health is None and not measured:  # no health figures (no soles it can read)
            out.append(f"plant health, {name}: {paint.bad('not measured')}")
            continue
        if nominal_health is None:  # a led scenario: no nominal run, the runs' health only
            head = f"plant health, {name}: no nominal run"
        else:
            nominal = nominal_health.get("failed_targets") or []
            head = f"plant health, {name}: nominal run " + paint.verdict(
                not nominal, "meets every target", "misses " + ", ".join(nominal)
            )
        if missed:
            n_ctrl = {
                s: len(st.get("controllers") or {}) for s, st in (exp.get("settings") or {}).items()
            }
            detail = "; ".join(
                f"{s} "
                + ", ".join(
                    f"{t} ({'all' if len(cs) == n_ctrl[s] else '/'.join(cs)})"
                    for t, cs in ts.items()
                )
                for s, ts in missed.items()
            )
            out.append(f"{head}; missed: {detail} (report.md table)")
        else:
            out.append(f"{head}; every setting meets them")
    return out


def summary_lines(
    results: Mapping[str, Any], run_folder: Path, *, colour: bool = False, quiet: bool = False
) -> list[str]:
    """The end-of-run summary (module doc)."""
    paint = _Paint(colour)
    folder = str(run_folder)
    report_html = Path(folder) / "report.html"
    verdicts = paper_lines(results, paint)
    if quiet:
        return [folder, *verdicts]
    wall = results.get("wall_time_s")
    wall_txt = f"{float(wall) / 60:.1f} min" if isinstance(wall, (int, float)) else "?"
    lines = [paint.bold(f"tdcflc reproduce: done in {wall_txt}")]
    lines += verdicts
    lines += failure_lines(results, paint)
    lines += health_lines(results, paint)
    failed = results.get("failed_stages") or []
    if failed:
        lines.append(paint.bad(f"stages that failed: {', '.join(failed)} (see report.md)"))
    lines.append(f"report: {Path(folder) / 'report.md'}")
    if report_html.exists():
        lines.append(f"  open it: xdg-open {report_html}   (or any browser)")
    lines.append(folder)
    return lines


def cop_line(name: str, entries: Sequence[tuple[str, Mapping]]) -> str | None:
    """The whole-body CoP check over every controller in one line (the detail stays in
    results.json and report.md)."""
    cops = [(c, e["cop"]) for c, e in entries if e.get("cop")]
    if not cops:
        return None
    worst_c, worst = min(cops, key=lambda ce: ce[1]["min_margin_m"])
    inside = min(e["fraction_inside_min"] for _, e in cops)
    return (
        f"{name}: CoP inside the loaded feet's support polygon on >= {100 * inside:.1f} % of the "
        f"checked samples of every run; worst signed distance {1e3 * worst['min_margin_m']:.3f} "
        f"mm ({worst_c}; > 0 inside, 1 mm tolerance)"
    )
