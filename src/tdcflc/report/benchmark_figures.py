"""The benchmark's frontier figure (``benchmark_frontier.png``), from its summary: for each
setting, every family's held-out curve per tuning repeat (thin), their mean in log RMS (the
procedure's expected curve, thick) and the band between the repeats' lowest and highest curve
(the design's spread; the intervals of the tables are the bootstrap's, in the summary)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from tdcflc.errors import ParameterError
from tdcflc.report._common import PathLike, _finish
from tdcflc.report.benchmark import SHORT, setting_title
from tdcflc.report.style import REFERENCE_COLOR, color_for, new_figure, style_context


def _curves(reps) -> tuple[np.ndarray, np.ndarray] | None:
    """(x grid, (n_repeats, n) log RMS) where every repeat is defined, else None."""
    pts = [np.asarray(r, dtype=float).reshape(-1, 2) for r in reps if len(r) >= 2]
    if not pts:
        return None
    lo = max(p[:, 0].min() for p in pts)
    hi = min(p[:, 0].max() for p in pts)
    if not lo < hi:
        return None
    x = np.geomspace(lo, hi, 80)
    y = np.array([np.interp(x, p[:, 0], np.log(p[:, 1])) for p in pts])
    return x, y


def benchmark_frontier_figure(
    summary: Mapping, *, tv_max: float = 3.2, out: PathLike | None = None
) -> Figure:
    """One panel per setting of ``summary``: RMS error [mrad] (log) against torque TV / TDC's."""
    blocks = summary.get("settings") if isinstance(summary, Mapping) else None
    if not blocks:
        raise ParameterError("summary must be a benchmark summary with at least one setting")
    with style_context():
        fig = new_figure(6.2 * len(blocks), 4.4)
        for k, block in enumerate(blocks):
            ax = fig.add_subplot(1, len(blocks), k + 1)
            for i, (c, reps) in enumerate(block["frontier"].items()):
                col = color_for(c, i)
                for r in reps:
                    p = np.asarray(r, dtype=float).reshape(-1, 2)
                    keep = p[:, 0] <= tv_max
                    ax.plot(p[keep, 0], p[keep, 1], "-", color=col, lw=0.6, alpha=0.35)
                cv = _curves(reps)
                if cv is not None:
                    x, y = cv
                    keep = x <= tv_max
                    ax.fill_between(x[keep], np.exp(y.min(0))[keep], np.exp(y.max(0))[keep],
                                    color=col, alpha=0.15, lw=0)  # fmt: skip
                    ax.plot(x[keep], np.exp(y.mean(0))[keep], "-", color=col, lw=1.8,
                            label=f"{SHORT.get(c, c)} ({len(reps)} repeats)")  # fmt: skip
            tdc = block["tdc"]["mean_rms_mrad"]
            ax.plot([1.0], [tdc], "s", color=color_for("tdc"), ms=6, label="TDC", zorder=5)
            for lv in sorted({e["tv_ratio"] for e in block["comparison"]["matched_tv"]}):
                ax.axvline(lv, color=REFERENCE_COLOR, ls=":", lw=0.6, alpha=0.5)
            ax.set_yscale("log")
            plain = FuncFormatter(lambda v, _pos: f"{v:g}")
            ax.yaxis.set_major_formatter(plain)
            ax.yaxis.set_minor_formatter(plain)
            ax.set_xlim(0.95, tv_max)
            ax.set_xlabel("torque total variation / TDC's [-]")
            ax.set_ylabel("RMS position error [mrad]")
            s = block["held_out_seeds"]
            ax.set_title(f"{setting_title(block).replace('`', '')}, {s['count']} held-out seeds",
                         fontsize=9)  # fmt: skip
            ax.legend(loc="upper right", fontsize=7)
    return _finish(fig, out)
