"""The run report ``report.md``, built from a ``results.json`` dict (schema ``tdcflc.results/1``).

:func:`render_report` returns the Markdown text; :func:`write_report` writes it atomically.
Partial results are fine: an experiment, setting, controller or metric that is missing is
listed as not run, never silently dropped. Numbers are quoted as mean +- std over the seeds.
The schema is documented in ``docs/report.md``. The paper comparison and its verdicts are
:mod:`tdcflc.report.verdicts`, the per-setting tables :mod:`tdcflc.report.tables`.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import quote

from tdcflc.errors import FileFormatError, ParameterError
from tdcflc.files import atomic_write_text
from tdcflc.report._mdformat import (
    _DASH,
    _float,
    _mapping,
    _ordered,
    _table,
    compact_json,
    md_code,
    md_fence,
    md_text,
)
from tdcflc.report.benchmark import benchmark_pointer
from tdcflc.report.frontier_section import frontier_section
from tdcflc.report.health import plant_health_section
from tdcflc.report.led_section import led_section
from tdcflc.report.schema import SCHEMA, problems
from tdcflc.report.tables import overview, setting_section
from tdcflc.report.verdicts import paper_comparison_section

MAX_SCHEMA_PROBLEMS_LISTED = 10


def declared_presets(results: Mapping[str, Any]) -> Mapping[str, Any]:
    """results.json's ``study.presets`` (the study's declaration: order and features of each
    preset), or an empty mapping for a file written before the declaration existed."""
    study = results.get("study")
    presets = study.get("presets") if isinstance(study, Mapping) else None
    return presets if isinstance(presets, Mapping) else {}


def declared_key_joints(results: Mapping[str, Any]) -> dict[str, tuple[str, ...]]:
    """Each preset's key joints as its declaration gives them (none declared: every joint)."""
    out = {}
    for name, p in declared_presets(results).items():
        feats = p.get("features") if isinstance(p, Mapping) else None
        joints = feats.get("key_joints") if isinstance(feats, Mapping) else None
        if isinstance(joints, list):
            out[name] = tuple(str(j) for j in joints)
    return out


FIGURE_CAPTIONS: dict[str, str] = {
    "fig2_membership": "Fig. 2: membership functions of err, Δerr and output",
    "fig3_surface": "Fig. 3: control surface of the FIS with all 21 rules",
    "fig3_surface_sign_consistent": "Fig. 3 (ours): control surface, sign-consistent rule base",
    "fig6_disturbance": "Fig. 6: disturbance on the left ankle pitch over one step",
    "fig7_response_tdc": "Fig. 7: reference and response of the left ankle pitch under TDC",
    "fig8_response_tdc_flc": "Fig. 8: reference and response of the left ankle pitch under TDC-FLC",
    "fig9_torque": "Fig. 9: input torque of the left ankle pitch",
    "fig10_filmstrip": "Fig. 10: successive 3D views of the tango walk",
    "mbar_paper_response_tdc": "Left ankle pitch under TDC with the paper's M̄ = 1",
    "torque_relay_vs_physical": "Left ankle torque: dry friction that sticks against the "
    "explicit-sign relay of the first version (the paper's 'splashing', Fig. 9)",
    "zmp_cop": "Planned ZMP against the simulated centre of pressure",
    "pso_convergence": "PSO convergence (best cost per iteration)",
    "double_support_torques": "Leg torques in double support, left against right",
    "joint_errors": "RMS position error per joint and controller",
    "pareto_frontier": "RMS error against torque total variation on the held-out seeds, both "
    "divided by plain TDC's: one frontier per correction; the paper gives only TDC-FLC / TDC = "
    "0.323 of the RMS error and no TV, drawn as a horizontal line",
    "video": "Video of the whole-body walk",
}
"""Captions of the figure keys the pipeline writes, in report order."""


# -- sections ------------------------------------------------------------------------------------
def _header(results: Mapping[str, Any]) -> list[str]:
    wall = results.get("wall_time_s")
    wall = _float(wall)
    wall_txt = _DASH if wall is None else f"{wall:.1f} s ({wall / 60:.1f} min)"
    rtfs = []
    for exp_name, exp in _mapping(results.get("experiments"), "experiments").items():
        for set_name, st in _mapping(exp.get("settings"), f"{exp_name}.settings").items():
            for ctrl, c in _mapping(st.get("controllers"), f"{exp_name}.{set_name}").items():
                r = _float(c.get("real_time_factor")) if isinstance(c, Mapping) else None
                if r is not None:
                    rtfs.append((r, md_text(f"{exp_name} / {set_name} / {ctrl}")))
    if rtfs:
        lo, hi = min(rtfs), max(rtfs)
        rtf_txt = f"{lo[0]:.3g}x ({lo[1]}) to {hi[0]:.3g}x ({hi[1]}); per controller below"
    else:
        rtf_txt = "not measured"
    rows = [
        ("command", md_code(results.get("command", _DASH))),
        ("tdcflc version", results.get("tdcflc_version", _DASH)),
        ("created (UTC)", results.get("created_utc", _DASH)),
        (
            "quick mode",
            {True: "yes (fewer seeds, shorter walks)", False: "no"}.get(
                results.get("quick"), _DASH
            ),
        ),
        ("wall time", wall_txt),
        ("real-time factor (simulated s / wall s, median over runs)", rtf_txt),
        ("results schema", results.get("schema", f"{_DASH} (missing; {SCHEMA} assumed)")),
    ]
    return ["## How this was produced", "", *_table(["", ""], rows)]


def _experiments(results: Mapping[str, Any], key_joints: Mapping[str, Sequence[str]]) -> list[str]:
    experiments = _mapping(results.get("experiments"), "experiments")
    out = ["## Results per experiment", ""]
    declared = tuple(declared_presets(results))
    if not experiments and not declared:
        return [*out, "No experiment in this file (and none declared).", ""]
    for exp_name in _ordered(
        list(experiments) + [e for e in declared if e not in experiments], declared
    ):
        exp = experiments.get(exp_name)
        if exp is None:
            out += [f"### Experiment {md_code(exp_name)}: not run", ""]
            continue
        exp = _mapping(exp, f"experiments.{exp_name}")
        out += [f"### Experiment {md_code(exp_name)}", ""]
        seeds = exp.get("seeds") or []
        if not isinstance(seeds, (list, tuple)):
            seeds = [seeds]
        out += [
            f"Seeds ({len(seeds)}, the same for every controller): "
            f"{', '.join(map(str, seeds)) or _DASH}",
            "",
        ]
        config = exp.get("config")
        if config:
            text = compact_json(config)
            out += [
                "<details><summary>configuration</summary>",
                "",
                *md_fence(text, "json"),
                "",
                "</details>",
                "",
            ]
        settings = _mapping(exp.get("settings"), f"experiments.{exp_name}.settings")
        if not settings:
            out += ["No setting of this experiment was run.", ""]
        keys = key_joints.get(exp_name, ())
        if len(settings) > 1:
            out += overview(exp_name, settings, keys)
        for set_name, st in settings.items():
            out += setting_section(exp_name, set_name, _mapping(st, f"{exp_name}.{set_name}"), keys)
        out += led_section(exp_name, exp)
    return out


def _messages(results: Mapping[str, Any]) -> list[str]:
    raw = results.get("messages") or []
    msgs = list(raw) if isinstance(raw, (list, tuple)) else [str(raw)]
    found = problems(results)
    if found:
        listed = found[:MAX_SCHEMA_PROBLEMS_LISTED]
        more = len(found) - len(listed)
        msgs.append(
            f"results.json departs from schema {SCHEMA} in {len(found)} place(s): "
            + "; ".join(listed)
            + (f"; and {more} more" if more > 0 else "")
        )
    out = ["## Messages", ""]
    out += [f"- {md_text(m)}" for m in msgs] if msgs else ["None."]
    return [*out, ""]


def _relative(path: str, base_dir: Path | None) -> str:
    p = Path(path)
    if base_dir is not None and p.is_absolute():
        try:
            return p.relative_to(base_dir.resolve()).as_posix()
        except ValueError:
            return os.path.relpath(p, base_dir.resolve())
    return p.as_posix()


def _figures(figures: Mapping[str, str], base_dir: Path | None) -> list[str]:
    out = ["## Figures", ""]
    if not figures:
        return [*out, "No figures were written.", ""]
    for key in _ordered(figures, tuple(FIGURE_CAPTIONS)):
        rel = _relative(str(figures[key]), base_dir)
        caption = md_text(FIGURE_CAPTIONS.get(key, key.replace("_", " ")))
        exists = base_dir is None or (base_dir / rel).exists()
        missing = "" if exists else " (file missing)"
        out += [f"### {caption}{missing}", ""]
        url = quote(rel, safe="/")  # every other character %-encoded: the link ends where it ends
        if Path(rel).suffix.lower() in (".png", ".jpg", ".jpeg", ".gif", ".svg"):
            out += [f"![{caption}]({url})", ""]
        else:
            out += [f"[{md_text(rel)}]({url})", ""]
    return out


def _deviations(deviations_md: str | None) -> list[str]:
    out = ["## Deviations from the paper", ""]
    if deviations_md is None or not deviations_md.strip():
        return [*out, "Not supplied with this report (see `docs/deviations.md`).", ""]
    lines = deviations_md.strip().splitlines()
    if lines and re.match(r"#\s", lines[0]):
        lines = lines[1:]  # drop the file's own title
    demoted = [("#" + ln) if re.match(r"#{1,5}\s", ln) else ln for ln in lines]
    return [*out, *demoted, ""]


# -- public API ------------------------------------------------------------------------------------
def render_report(
    results: Mapping[str, Any],
    figures: Mapping[str, str] | None = None,
    *,
    base_dir: str | os.PathLike[str] | None = None,
    deviations_md: str | None = None,
    key_joints: Mapping[str, Sequence[str]] | None = None,
) -> str:
    """The Markdown text of the report.

    ``figures`` (key -> path) is merged over ``results["figures"]``; paths are written relative
    to ``base_dir`` (the folder of report.md), and a figure missing there is flagged.
    ``key_joints`` overrides the declared key joints (results.json ``study``) per experiment.
    """
    if not isinstance(results, Mapping):
        raise ParameterError(f"results must be a dict (results.json), got {type(results).__name__}")
    schema = results.get("schema")
    if schema is not None and schema != SCHEMA:
        raise FileFormatError(f"results schema {schema!r} is not supported; valid: {SCHEMA!r}")
    figs = {**_mapping(results.get("figures"), "figures"), **dict(figures or {})}
    base = None if base_dir is None else Path(base_dir)
    keys = {**declared_key_joints(results), **dict(key_joints or {})}
    lines = [
        "# tdcflc run report: TDC and TDC-FLC on a MuJoCo humanoid",
        "",
        'A reproduction of D. S. Ahn, "Control of Humanoid Robots Using Time-Delay-Estimation '
        "and Fuzzy Logic Systems\": the paper's left-ankle experiment and a whole-body walk. "
        "Errors are q_d − q; RMS error = sqrt(mean(e²)) over a run; torque TV (total variation) "
        "= Σ|τ_k − τ_{k−1}| over a run (chattering); mean ± std over the seeds of complete runs.",
        "",
    ]
    lines += _header(results)
    lines += paper_comparison_section(results)
    lines += frontier_section(results)
    lines += benchmark_pointer(results)
    lines += plant_health_section(results)
    lines += _experiments(results, keys)
    lines += _messages(results)
    lines += _figures(figs, base)
    lines += _deviations(deviations_md)
    return "\n".join(lines).rstrip() + "\n"


def write_report(
    results: Mapping[str, Any],
    figures: Mapping[str, str] | None,
    out_path: str | os.PathLike[str],
    deviations_md: str | None = None,
    *,
    key_joints: Mapping[str, Sequence[str]] | None = None,
) -> Path:
    """Write ``report.md`` to ``out_path`` atomically (see :func:`render_report`).

    Returns the path written.
    """
    target = Path(out_path)
    text = render_report(
        results, figures, base_dir=target.parent, deviations_md=deviations_md, key_joints=key_joints
    )
    return atomic_write_text(target, text)


def load_results(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a ``results.json``; a clear FileFormatError if it is not JSON or not our schema."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise ParameterError(f"results file {str(p)!r} does not exist") from None
    except json.JSONDecodeError as exc:
        raise FileFormatError(f"{str(p)!r} is not valid JSON: {exc}") from None
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        got = data.get("schema") if isinstance(data, dict) else type(data).__name__
        raise FileFormatError(f"{str(p)!r} has schema {got!r}; valid: {SCHEMA!r}")
    return data
