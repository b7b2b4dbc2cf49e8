"""Figures of the walk: planned ZMP against simulated CoP, PSO convergence, the two legs'
torques in double support, and per-joint errors; from plain numpy arrays and dicts.

Same conventions as :mod:`tdcflc.report.figures` (which re-exports these): validated inputs,
a returned Figure, saved at 150 dpi when ``out`` is given, units on every axis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from tdcflc.errors import ParameterError
from tdcflc.report._common import (
    PathLike,
    _finish,
    _limit,
    _matrix,
    _nonempty,
    _shade_support,
    _support,
    _time,
    _vector,
    at_limit_fraction,
    moving_average,
    rms,
)
from tdcflc.report.style import color_for, new_figure, style_context


# -- ZMP and CoP -----------------------------------------------------------------------------
def _polygons(foot_polygons: object) -> list[tuple[str | None, np.ndarray]]:
    if foot_polygons is None:
        return []
    items = (
        list(foot_polygons.items())
        if isinstance(foot_polygons, Mapping)
        else [(None, p) for p in foot_polygons]  # type: ignore[union-attr]
    )
    out = []
    for k, p in items:
        a = np.asarray(p, dtype=float)
        if a.ndim != 2 or a.shape[1] != 2 or a.shape[0] < 3 or not np.isfinite(a).all():
            raise ParameterError(
                f"foot polygon {k!r} must be a finite (K>=3, 2) array of x, y [m], got {a.shape}"
            )
        out.append((None if k is None else str(k), a))
    return out


def zmp_cop_figure(
    t: object,
    zmp_xy: object,
    cop_xy: object,
    support: object,
    foot_polygons: Mapping[str, object] | Sequence[object] | None = None,
    *,
    cop_window_s: float | None = 0.02,
    out: PathLike | None = None,
) -> Figure:
    """The planned ZMP against the CoP of the simulated contact forces, in the ground plane.

    Left: top view, x (forward) against y (left) [m], with the foot polygons (dict label ->
    (K, 2) or a list of (K, 2) arrays, world frame) when given. Right: x(t) and y(t) with the
    support phases shaded. ``cop_xy`` may hold NaN where no foot touches the ground, ``zmp_xy``
    where no plan exists; NaN samples are gaps. The CoP of a 1 kHz contact log jitters from
    sample to sample: it is drawn faint as measured and bold as a centred moving average over
    ``cop_window_s`` [s] (display only; None draws only the raw CoP).
    """
    tt = _time(t)
    n = tt.size
    z = _matrix("zmp_xy", zmp_xy, n, 2, allow_nan=True)
    c = _matrix("cop_xy", cop_xy, n, 2, allow_nan=True)
    s = _support(support, n)
    polys = _polygons(foot_polygons)
    window = 1
    if cop_window_s is not None:
        if not cop_window_s > 0:
            raise ParameterError(f"cop_window_s [s] must be > 0 or None, got {cop_window_s!r}")
        dt = float(np.median(np.diff(tt))) if n > 1 else 1.0
        window = max(1, round(cop_window_s / dt))
    c_avg = moving_average(c, window) if window > 1 else None
    avg_label = f"simulated CoP, {cop_window_s * 1e3:.0f} ms mean" if c_avg is not None else ""
    with style_context():
        fig = new_figure(10.0, 4.8)
        left, right = fig.subfigures(1, 2, width_ratios=(1.0, 1.2))
        ax = left.subplots()
        for i, (lab, p) in enumerate(polys):
            closed = np.vstack([p, p[:1]])
            ax.fill(closed[:, 0], closed[:, 1], color="#bdbdbd", alpha=0.35, lw=0)
            ax.plot(
                closed[:, 0],
                closed[:, 1],
                color="#636363",
                lw=0.8,
                label="support polygon / feet" if i == 0 else None,
            )
            if lab:
                ax.text(*p.mean(axis=0), lab, ha="center", va="center", fontsize=7)
        raw_style = {"lw": 0.4, "alpha": 0.3} if c_avg is not None else {"lw": 0.8}
        ax.plot(c[:, 0], c[:, 1], color="#d62728", label="simulated CoP", **raw_style)
        if c_avg is not None:
            ax.plot(c_avg[:, 0], c_avg[:, 1], color="#a50f15", lw=1.0, label=avg_label)
        ax.plot(z[:, 0], z[:, 1], color="#000000", ls="--", lw=1.4, label="planned ZMP", zorder=4)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (forward) [m]")
        ax.set_ylabel("y (left) [m]")
        ax.set_title("top view")
        ax.legend(loc="best")
        ax_x, ax_y = right.subplots(2, 1, sharex=True)
        for k, (axk, name) in enumerate(((ax_x, "x"), (ax_y, "y"))):
            _shade_support(axk, tt, s, labels=k == 0)
            axk.plot(tt, c[:, k], color="#d62728", label="simulated CoP", **raw_style)
            if c_avg is not None:
                axk.plot(tt, c_avg[:, k], color="#a50f15", lw=1.0, label=avg_label)
            axk.plot(tt, z[:, k], color="#000000", ls="--", lw=1.4, label="planned ZMP", zorder=4)
            axk.set_ylabel(f"{name} [m]")
        ax_x.legend(loc="best", ncols=2)
        ax_y.set_xlabel("time [s]")
        fig.suptitle("planned ZMP and simulated centre of pressure")
    return _finish(fig, out)


# -- PSO convergence -------------------------------------------------------------------------
def convergence_figure(
    history: Mapping[str, object], *, out: PathLike | None = None, log: bool | None = None
) -> Figure:
    """PSO cost per iteration (dict label -> (n_iter,), e.g. the best and the swarm mean).

    Log scale when every cost is > 0 (``log=None``); the legend gives each final value.
    """
    d = _nonempty("history", history)
    series = {str(k): _vector(f"history[{k!r}]", v) for k, v in d.items()}
    positive = all(np.all(v > 0) for v in series.values())
    use_log = positive if log is None else bool(log)
    if use_log and not positive:
        raise ParameterError("log=True needs every cost > 0")
    with style_context():
        fig = new_figure(6.0, 3.6)
        ax = fig.subplots()
        for i, (lab, v) in enumerate(series.items()):
            ax.plot(
                np.arange(v.size),
                v,
                color=color_for(lab, i),
                marker="." if v.size < 60 else None,
                label=f"{lab} (final {v[-1]:.4g})",
            )
        if use_log:
            ax.set_yscale("log")
        ax.set_xlabel("iteration [-]")
        ax.set_ylabel("cost [-]")
        ax.set_title("PSO convergence")
        ax.legend(loc="best")
    return _finish(fig, out)


# -- double support ----------------------------------------------------------------------------
def double_support_torques_figure(
    t: object,
    tau_left_leg: object,
    tau_right_leg: object,
    support: object,
    joint_names: Sequence[str],
    *,
    torque_limit_nm: float | None = None,
    out: PathLike | None = None,
) -> Figure:
    """Torques [N m] of the two legs' joints, left against right, with double support shaded.

    Wind-up of internal forces in the closed chain of double support shows as the two legs'
    torques of a joint pair drifting apart (or to the limit) while the shading is on. Each panel's
    title gives the RMS torque of both legs over the double-support samples and, with
    ``torque_limit_nm``, the fraction of those samples within 2 % of the limit.
    """
    tt = _time(t)
    torque_limit_nm = _limit(torque_limit_nm)
    names = [str(j) for j in joint_names]
    if not names:
        raise ParameterError("joint_names must name the leg joints (one per column), got none")
    L = _matrix("tau_left_leg", tau_left_leg, tt.size, len(names))
    R = _matrix("tau_right_leg", tau_right_leg, tt.size, len(names))
    s = _support(support, tt.size)
    ds = s == "double"
    ncols = 2 if len(names) > 1 else 1
    nrows = -(-len(names) // ncols)
    with style_context():
        fig = new_figure(9.0, 1.9 * nrows + 0.6)
        axes = np.atleast_1d(fig.subplots(nrows, ncols, sharex=True, squeeze=False)).ravel()
        for k, name in enumerate(names):
            ax = axes[k]
            _shade_support(ax, tt, s, labels=k == 0)
            ax.plot(tt, L[:, k], color="#1f77b4", lw=0.8, label="left leg")
            ax.plot(tt, R[:, k], color="#d62728", lw=0.8, label="right leg")
            if torque_limit_nm is not None:
                for sign in (1.0, -1.0):
                    ax.axhline(sign * torque_limit_nm, color="#000000", ls=":", lw=0.8)
            if ds.any():
                extra = f": double-support RMS L {rms(L[ds, k]):.3g}, R {rms(R[ds, k]):.3g} N m"
                if torque_limit_nm is not None:
                    at_l = at_limit_fraction(L[ds, k], torque_limit_nm)
                    at_r = at_limit_fraction(R[ds, k], torque_limit_nm)
                    extra += f", at limit L {at_l:.0%}, R {at_r:.0%}"
            else:
                extra = " (no double support)"
            ax.set_title(name + extra, fontsize=8)
            ax.set_ylabel("torque [N m]")
        for ax in axes[len(names) :]:
            ax.set_visible(False)
        for ax in axes[-ncols:]:
            ax.set_xlabel("time [s]")
        fig.suptitle("leg torques, left against right (grey: double support)")
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=5)
    return _finish(fig, out)


# -- per-joint errors --------------------------------------------------------------------------
def joint_errors_figure(
    errors: Mapping[str, Mapping[str, tuple[float, float]]],
    *,
    quantity: str = "RMS position error",
    unit: str = "deg",
    out: PathLike | None = None,
) -> Figure:
    """Bar chart per joint: ``errors[controller][joint] = (mean, std)``, bars with std whiskers.

    Joints missing for a controller leave a gap (no bar), so partial results still plot.
    """
    d = _nonempty("errors", errors)
    joints: list[str] = []
    for ctrl, per_joint in d.items():
        _nonempty(f"errors[{ctrl!r}]", per_joint)
        for j, ms in per_joint.items():
            a = np.asarray(ms, dtype=float)
            if a.shape != (2,) or not np.isfinite(a).all() or a[1] < 0:
                raise ParameterError(
                    f"errors[{ctrl!r}][{j!r}] must be a finite (mean, std>=0) pair, got {ms!r}"
                )
            if j not in joints:
                joints.append(str(j))
    n_c = len(d)
    width = 0.8 / n_c
    x = np.arange(len(joints))
    with style_context():
        fig = new_figure(min(12.0, max(6.0, 0.12 * len(joints) * n_c + 2.0)), 4.0)
        ax = fig.subplots()
        for i, (ctrl, per_joint) in enumerate(d.items()):
            mean = np.array([per_joint[j][0] if j in per_joint else np.nan for j in joints])
            std = np.array([per_joint[j][1] if j in per_joint else np.nan for j in joints])
            ax.bar(
                x + (i - (n_c - 1) / 2) * width,
                mean,
                width,
                yerr=std,
                capsize=2,
                color=color_for(str(ctrl), i),
                label=str(ctrl),
                error_kw={"elinewidth": 0.7},
            )
        ax.set_xticks(x, joints, rotation=60, ha="right")
        ax.set_ylabel(f"{quantity} [{unit}]")
        ax.set_title(f"{quantity} per joint (mean and std over seeds)")
        ax.legend(loc="best", ncols=min(n_c, 3))
        ax.grid(axis="x", visible=False)
    return _finish(fig, out)
