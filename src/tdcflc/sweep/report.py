"""``tdcflc sweep report``: tables, plots and report.md from a store, reading only the columns
it needs (never the whole rows, never a log: the store holds none).

- **cells**: the parameters that take more than one value in the store ("swept");
- **means**: per (preset, setting, controller, cell) the run counts by status and the mean ± std
  (population, ddof 0, as ``tdcflc.sim.metrics.mean_std``) over the complete runs of the chosen
  metric and of the torque total variation; a row's metric is its test joint's, or the mean over
  the test joints when there are several (the whole-body walk);
- **paired ratios**: per cell, each controller's metric over the baseline's on the same seed,
  preset, setting and cell (the baseline ignores some parameters, e.g. plain TDC the correction
  gains: it is paired on the others), mean ± std over the seeds and on how many it is lower;
- **plots**: the metric against each swept parameter, one line per controller (averaged over the
  other swept parameters), and the RMS-error-vs-torque-TV frontier of every controller's cells.
"""

from __future__ import annotations

import math
import shutil
import warnings
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tdcflc.errors import ParameterError
from tdcflc.report._mdformat import _num, _stat, _table
from tdcflc.sweep import runs as R
from tdcflc.sweep.store import ResultStore

ID = ("preset", "setting", "controller", "seed", "status")
STATUSES = ("complete", "fell", "diverged", "error")
METRICS = ("rms_error_rad", "max_error_rad", "rms_torque_nm", "torque_tv_nm")
TV = "torque_tv_nm"
MAX_TABLE_ROWS = 200
"""report.md shows at most this many rows per table; the CSV files beside it hold all."""


@dataclass(frozen=True)
class Summary:
    metric: str
    baseline: str | None
    swept: tuple[str, ...]
    means: list[dict]
    paired: list[dict]
    n_rows: int
    status_counts: dict[str, int]
    errors: list[dict]


def _joint_mean(table, metric: str) -> np.ndarray:
    cols = [c for c in table.column_names if c.startswith("metric.") and c.endswith("." + metric)]
    if not cols:
        return np.full(table.num_rows, np.nan)
    m = np.column_stack([table.column(c).to_numpy(zero_copy_only=False) for c in cols])
    m = m.astype(float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a row of a failed run: all null
        return np.nanmean(m, axis=1)


def _mean_std(x: Sequence[float]) -> dict:
    v = np.asarray(x, dtype=float)
    if v.size == 0:
        return {"mean": math.nan, "std": math.nan}
    return {"mean": float(np.mean(v)), "std": float(np.std(v))}


def summarize(
    store: ResultStore, *, metric: str = "rms_error_rad", baseline: str | None = None
) -> Summary:
    """The tables of the report (see the module doc)."""
    if metric not in METRICS:
        raise ParameterError(f"metric {metric!r} is unknown; valid: {', '.join(METRICS)}")
    schema = store.schema()
    params = [p for p in R.PARAMETER_NAMES if p in schema.names]
    wanted = [
        *ID,
        *params,
        *(
            n
            for n in schema.names
            if n.startswith("metric.") and n.rsplit(".", 1)[1] in {metric, TV}
        ),
    ]
    t = store.table(wanted)
    n = t.num_rows
    cols = {c: t.column(c).to_pylist() for c in (*ID, *params)}
    swept = tuple(p for p in params if len({v for v in cols[p] if v is not None}) > 1)
    y = _joint_mean(t, metric)
    tv = _joint_mean(t, TV)
    controllers = sorted(set(cols["controller"]))
    if baseline is None:
        baseline = "tdc" if "tdc" in controllers else None
    elif baseline not in controllers:
        raise ParameterError(
            f"baseline {baseline!r} has no row in the store; valid: {', '.join(controllers)}"
        )

    groups: dict[tuple, dict] = defaultdict(
        lambda: {"status": defaultdict(int), "y": [], "tv": [], "seed_y": {}}
    )
    for i in range(n):
        cell = tuple(cols[p][i] for p in swept)
        g = groups[(cols["preset"][i], cols["setting"][i], cols["controller"][i], cell)]
        g["status"][cols["status"][i]] += 1
        if cols["status"][i] == "complete":
            g["y"].append(y[i])
            g["tv"].append(tv[i])
            g["seed_y"][cols["seed"][i]] = y[i]
    order = sorted(groups, key=lambda k: (k[0], k[1], k[2], tuple(_sortable(v) for v in k[3])))
    means = []
    for k in order:
        g = groups[k]
        means.append(
            {
                "preset": k[0],
                "setting": k[1],
                "controller": k[2],
                **dict(zip(swept, k[3], strict=True)),
                "n_runs": sum(g["status"].values()),
                **{f"n_{s}": g["status"].get(s, 0) for s in STATUSES},
                metric: _mean_std(g["y"]),
                TV: _mean_std(g["tv"]),
            }
        )
    paired = []
    if baseline is not None:
        acts = [R.PARAMETERS[p].acts_on(baseline) for p in swept]
        for k in order:
            if k[2] == baseline:
                continue
            base_cell = tuple(v if a else None for v, a in zip(k[3], acts, strict=True))
            b = groups.get((k[0], k[1], baseline, base_cell))
            if b is None:
                continue
            g = groups[k]
            ratios = [v / b["seed_y"][s] for s, v in g["seed_y"].items() if s in b["seed_y"]]
            if not ratios:
                continue
            paired.append(
                {
                    "preset": k[0],
                    "setting": k[1],
                    "controller": k[2],
                    **dict(zip(swept, k[3], strict=True)),
                    "n_pairs": len(ratios),
                    "ratio": _mean_std(ratios),
                    "n_lower": int(sum(r < 1.0 for r in ratios)),
                }
            )
    status_counts: dict[str, int] = defaultdict(int)
    for s in cols["status"]:
        status_counts[s] += 1
    errors = []
    if status_counts.get("error"):
        import pyarrow.compute as pc

        e = store.table(
            ["key", "controller", "seed", "error.type", "error.message"],
            filter=pc.field("status") == "error",
        )
        errors = e.slice(0, 20).to_pylist()
    return Summary(metric, baseline, swept, means, paired, n, dict(status_counts), errors)


def _sortable(v):
    return (0, v) if v is not None else (1, 0)


# --------------------------------------------------------------------------- figures
def _figures(summary: Summary, out: Path) -> list[str]:
    from tdcflc.report.style import color_for, new_figure, save_figure, style_context

    names = []
    cases = sorted({(m["preset"], m["setting"]) for m in summary.means})
    controllers = sorted({m["controller"] for m in summary.means})
    metric = summary.metric
    for p in summary.swept:
        if R.PARAMETERS[p].kind is str:  # designs: no axis to plot them on (the frontier has them)
            continue
        with style_context():
            fig = new_figure(3.6 * len(cases), 3.0)
            axes = fig.subplots(1, len(cases), squeeze=False)[0]
            for ax, (preset, setting) in zip(axes, cases, strict=True):
                for i, c in enumerate(controllers):
                    pts = defaultdict(list)
                    for m in summary.means:
                        if (m["preset"], m["setting"], m["controller"]) != (preset, setting, c):
                            continue
                        if m.get(p) is not None and math.isfinite(m[metric]["mean"]):
                            pts[m[p]].append(m[metric]["mean"])
                    if not pts:
                        continue
                    xs = sorted(pts)
                    ys = [float(np.mean(pts[x])) for x in xs]
                    ax.plot(xs, ys, "o-", color=color_for(c, i), label=c, ms=3)
                xs_all = [m[p] for m in summary.means if m.get(p) is not None]
                if xs_all and min(xs_all) > 0 and max(xs_all) / min(xs_all) > 30:
                    ax.set_xscale("log")
                if "rms" in metric or "max" in metric:
                    ax.set_yscale("log")
                ax.set_xlabel(p)
                ax.set_ylabel(metric)
                ax.set_title(f"{preset} / {setting}")
                if ax.get_legend_handles_labels()[0]:
                    ax.legend()
            name = f"{metric}_vs_{p}.png"
            save_figure(fig, out / name)
            names.append(name)
    with style_context():
        fig = new_figure(3.6 * max(1, len(cases)), 3.2)
        axes = fig.subplots(1, max(1, len(cases)), squeeze=False)[0]
        for ax, (preset, setting) in zip(axes, cases, strict=False):
            for i, c in enumerate(controllers):
                pts = [
                    (m[TV]["mean"], m[metric]["mean"])
                    for m in summary.means
                    if (m["preset"], m["setting"], m["controller"]) == (preset, setting, c)
                    and math.isfinite(m[metric]["mean"])
                ]
                if not pts:
                    continue
                xs, ys = zip(*pts, strict=True)
                col = color_for(c, i)
                ax.scatter(xs, ys, s=8, color=col, alpha=0.5)
                front = pareto_front(pts)
                ax.plot(*zip(*front, strict=True), "-", color=col, label=c)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("torque TV [N m]")
            ax.set_ylabel(metric)
            ax.set_title(f"{preset} / {setting}: frontier")
            if ax.get_legend_handles_labels()[0]:
                ax.legend()
        save_figure(fig, out / "frontier.png")
        names.append("frontier.png")
    return names


def pareto_front(points: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
    """The points no other point beats on both coordinates (lower is better), by x."""
    front: list[tuple[float, float]] = []
    for x, y in sorted(points):
        if not front or y < front[-1][1]:
            front.append((x, y))
    return front


# --------------------------------------------------------------------------- report.md
def _cell_text(v) -> str:
    """A cell's value in a table: a number, or a design (a JSON text) by its digest, which
    ``sha256(value)[:8]`` finds in the store's ``correction.design`` column."""
    if isinstance(v, str):
        import hashlib

        return f"design {hashlib.sha256(v.encode()).hexdigest()[:8]}"
    return _num(v)


def _head(e: dict, swept: Sequence[str]) -> list[str]:
    cell = [_cell_text(e[p]) if e.get(p) is not None else "(any)" for p in swept]
    return [e["preset"], e["setting"], e["controller"], *cell]


def _csv(path: Path, entries: list[dict]) -> None:
    import csv

    from tdcflc.files import atomic_open

    if not entries:
        return
    header: list[str] = []
    for e in entries:
        for k, v in e.items():
            ks = [f"{k}.mean", f"{k}.std"] if isinstance(v, dict) else [k]
            header += [x for x in ks if x not in header]
    with atomic_open(path, "w") as f:
        w = csv.writer(f)
        w.writerow(header)
        for e in entries:
            flat = {}
            for k, v in e.items():
                if isinstance(v, dict):
                    flat[f"{k}.mean"], flat[f"{k}.std"] = v["mean"], v["std"]
                else:
                    flat[k] = v
            w.writerow([flat.get(h, "") for h in header])


def write_report(
    store_dir: str | Path,
    out: str | Path | None = None,
    *,
    metric: str = "rms_error_rad",
    baseline: str | None = None,
    figures: bool = True,
) -> Path:
    """Write report.md, means.csv, paired.csv and the figures into ``out`` (default
    ``<store>/report``); the folder is built beside and swapped in whole."""
    store = ResultStore(store_dir)
    s = summarize(store, metric=metric, baseline=baseline)
    target = Path(out) if out is not None else store.path / "report"
    tmp = target.with_name(target.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    figs = _figures(s, tmp) if figures and s.means else []
    _csv(tmp / "means.csv", s.means)
    _csv(tmp / "paired.csv", s.paired)
    lines = [
        f"# Sweep report: {store.path.name}",
        "",
        f"{s.n_rows} runs in the store: "
        + ", ".join(f"{n} {k}" for k, n in sorted(s.status_counts.items()))
        + ". Metric: "
        + f"`{metric}` (mean over the test joints when there are several); mean ± std over the "
        "complete runs (fell, diverged and error rows are counted, never averaged).",
        "",
        "Swept parameters: " + (", ".join(f"`{p}`" for p in s.swept) or "none") + ".",
        "",
        "## Means per cell",
        "",
        *_table(
            [
                *("preset", "setting", "controller"),
                *s.swept,
                *("runs", *STATUSES, metric, TV),
            ],
            [
                [
                    *_head(e, s.swept),
                    *(str(e[k]) for k in ("n_runs", *(f"n_{x}" for x in STATUSES))),
                    _stat(e[metric]),
                    _stat(e[TV]),
                ]
                for e in s.means[:MAX_TABLE_ROWS]
            ],
        ),
    ]
    if len(s.means) > MAX_TABLE_ROWS:
        lines += [f"({len(s.means) - MAX_TABLE_ROWS} more rows in means.csv)", ""]
    if s.paired:
        lines += [
            f"## Paired ratios to {s.baseline} (same seed; < 1 is better)",
            "",
            "(any): a parameter the baseline ignores.",
            "",
            *_table(
                ["preset", "setting", "controller", *s.swept, "pairs", "ratio", "lower on"],
                [
                    [
                        *_head(e, s.swept),
                        str(e["n_pairs"]),
                        _stat(e["ratio"]),
                        f"{e['n_lower']} of {e['n_pairs']}",
                    ]
                    for e in s.paired[:MAX_TABLE_ROWS]
                ],
            ),
        ]
    if s.errors:
        lines += ["## Runs that raised (first 20)", ""]
        lines += [
            f"- `{e['key'][:12]}` {e['controller']} seed {e['seed']}: {e['error.type']}: "
            f"{(e['error.message'] or '').splitlines()[0][:200]}"
            for e in s.errors
        ]
        lines += [""]
    if figs:
        lines += ["## Figures", ""] + [f"![{f}]({f})" for f in figs] + [""]
    (tmp / "report.md").write_text("\n".join(lines), encoding="utf-8")
    old = target.with_name(target.name + ".old")
    shutil.rmtree(old, ignore_errors=True)
    if target.exists():
        target.rename(old)
    tmp.rename(target)
    shutil.rmtree(old, ignore_errors=True)
    return target
