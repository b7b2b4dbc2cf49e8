"""The benchmark's shipped summary: what the tables, the figure and the README's "what survives"
are made of, taken from one or more ``tdcflc benchmark`` results (the main setting and the
torque-limited carry-over) and the plant's health of their held-out runs.

The package ships one (``tdcflc/data/benchmark/paper-ankle.json``, read by
:func:`tdcflc.report.benchmark.shipped_summary`), as it ships the design file: ``tdcflc
reproduce``'s report points to its numbers, and the README's benchmark section is rendered from
it (:mod:`tdcflc.report.benchmark`), so no number is typed. The summary keeps means and
intervals, never per-seed values; the full results stay in the benchmark's JSON and store.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from tdcflc.errors import ParameterError
from tdcflc.files import utc_timestamp

RESULT_SCHEMA = "tdcflc.benchmark"
"""The schema of ``tdcflc benchmark``'s results (:data:`tdcflc.study.benchmark.SCHEMA`; a test
keeps them equal: report reads the results, it does not import the study)."""

SUMMARY_SCHEMA = "tdcflc.benchmark-summary"
SUMMARY_VERSION = 1
SHIPPED = "paper-ankle.json"
"""The shipped summary's file name in ``tdcflc/data/benchmark``."""

_KEEP = ("matched_tv", "matched_rms", "integrated_gap", "vs_tdc")


def _checked(result: Mapping, i: int) -> Mapping:
    if not isinstance(result, Mapping) or result.get("schema") != RESULT_SCHEMA:
        raise ParameterError(
            f"result {i}: not a tdcflc benchmark result (schema {RESULT_SCHEMA!r}, got "
            f"{result.get('schema') if isinstance(result, Mapping) else type(result).__name__!r})"
        )
    return result


def _with_seed_only(full: Sequence[Mapping], seeds_only: Sequence[Mapping]) -> list[dict]:
    """Each entry of ``full`` with the seed-only interval of the same entry beside its own."""
    out = []
    for e, s in zip(full, seeds_only, strict=True):
        d = {k: v for k, v in e.items() if k not in ("confidence", "n_bootstrap", "n_seeds")}
        d["ci_seeds_only"] = s["ci"]
        out.append(d)
    return out


def _frontier(result: Mapping) -> dict:
    """Per family and repeat, its held-out designs as (TV / TDC's, mean RMS [mrad]) by TV."""
    tdc_tv = float(result["tdc"]["mean_tv_nm"])
    out = {}
    for c, reps in result["heldout"].items():
        out[c] = [
            sorted([d["mean_tv_nm"] / tdc_tv, 1e3 * d["mean_rms_rad"]] for d in rep) for rep in reps
        ]
    return out


def setting_block(result: Mapping, health: Mapping | None = None) -> dict:
    """One benchmark result as the summary keeps it (module doc)."""
    cmp, seeds_only = result["comparison"], result["comparison_seeds_only"]
    seeds = result["budget"]["seeds"]
    return {
        "setting": result["setting"],
        "created_utc": result.get("created_utc"),
        "command": result.get("command"),
        "carried_over_from": result.get("carried_over_from"),
        "held_out_seeds": {"first": seeds[0], "last": seeds[-1], "count": len(seeds)},
        "repeats": result["budget"]["repeats"],
        "tune_budget": result["budget"]["tune"],
        "selected_per_repeat": result["selected_per_repeat"],
        "failed_designs": result["failed_designs"],
        "runs": result["runs"],
        "wall_time_s": result["wall_time_s"],
        "workers": result.get("workers"),
        "tdc": {
            "mean_rms_mrad": 1e3 * float(result["tdc"]["mean_rms_rad"]),
            "mean_tv_nm": float(result["tdc"]["mean_tv_nm"]),
        },
        "covered_ratio": cmp["covered_ratio"],
        "comparison": {k: _with_seed_only(cmp[k], seeds_only[k]) for k in _KEEP},
        "untuned": result.get("untuned", {}),
        "frontier": _frontier(result),
        "health": dict(health) if health is not None else None,
    }


def summarize(
    results: Sequence[Mapping],
    health: Sequence[Mapping | None] | None = None,
    *,
    command: str = "",
) -> dict:
    """The summary of ``results`` (the first is the main setting's; the others, carry-overs of
    its designs to other settings), each with the plant-health summary of its held-out runs
    (``health``: per controller, as :func:`tdcflc.study.montecarlo.summarize` gives it)."""
    if not results:
        raise ParameterError("summarize needs at least one benchmark result, got none")
    results = [_checked(r, i) for i, r in enumerate(results)]
    health = list(health) if health is not None else [None] * len(results)
    if len(health) != len(results):
        raise ParameterError(
            f"health must have one entry per result ({len(results)}), got {len(health)}"
        )
    first = results[0]
    if first.get("carried_over_from"):
        raise ParameterError("the first result must be the tuned benchmark, not a carry-over")
    names = [r["setting"] for r in results]
    if len(set(names)) != len(names):
        raise ParameterError(f"one result per setting, got settings {names}")
    for r in results[1:]:
        if r["preset"] != first["preset"] or r["families"] != first["families"]:
            raise ParameterError(
                f"result of setting {r['setting']!r}: preset/families differ from the first's"
            )
    return {
        "schema": SUMMARY_SCHEMA,
        "version": SUMMARY_VERSION,
        "created_utc": utc_timestamp(),
        "command": command,
        "preset": first["preset"],
        "families": list(first["families"]),
        "comparisons": [list(p) for p in first["comparisons"]],
        "settings": [setting_block(r, h) for r, h in zip(results, health, strict=True)],
    }


def check_summary(summary: Mapping, where: str = "summary") -> Mapping:
    """``summary`` if it is a benchmark summary this version reads, else a clear error."""
    if not isinstance(summary, Mapping) or summary.get("schema") != SUMMARY_SCHEMA:
        raise ParameterError(f"{where}: not a tdcflc benchmark summary ({SUMMARY_SCHEMA!r})")
    if summary.get("version") != SUMMARY_VERSION:
        raise ParameterError(
            f"{where}: summary version {summary.get('version')!r}; this tdcflc reads "
            f"version {SUMMARY_VERSION}"
        )
    return summary
