"""The paper's figures (Fig. 6-9) and ours, from plain numpy arrays and dicts.

Every function validates its inputs (a :class:`ParameterError` names the argument, its shape
and what is valid), returns a :class:`matplotlib.figure.Figure`, and saves it at 150 dpi when
``out`` is given. Units are on every axis: time [s], angles [rad] (with a [deg] axis beside),
torques [N m], positions [m].
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from tdcflc.errors import ParameterError
from tdcflc.report.style import (
    REFERENCE_COLOR,
    SUPPORT_COLORS,
    color_for,
    new_figure,
    save_figure,
    style_context,
)

SUPPORT_PHASES = ("left", "right", "double", "none")
"""Support labels accepted; ``none`` (no foot on the ground) is not shaded."""
_RAD2DEG = 180.0 / np.pi

PathLike = str | os.PathLike[str]


# -- input checks ----------------------------------------------------------------------------
def _vector(
    name: str,
    x: object,
    n: int | None = None,
    *,
    allow_nan: bool = False,
    allow_inf: bool = False,
) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise ParameterError(f"{name} must be a non-empty 1-D array, got shape {a.shape}")
    if n is not None and a.size != n:
        raise ParameterError(f"{name} must have {n} samples (as many as t), got {a.size}")
    if allow_inf:
        return a
    bad = np.isinf(a) if allow_nan else ~np.isfinite(a)
    if bad.any():
        raise ParameterError(
            f"{name} has {int(bad.sum())} non-finite values (first at index {int(np.argmax(bad))})"
        )
    return a


def _finite_prefix(name: str, x: object, n: int) -> tuple[np.ndarray, int | None]:
    """``x`` as floats with every sample from its first non-finite one set to NaN.

    Returns the array and the index of that first non-finite sample (None if all are finite).
    A simulation that diverged is shown up to where it diverged.
    """
    a = _vector(name, x, n, allow_nan=True, allow_inf=True)
    bad = ~np.isfinite(a)
    if a.size and bad[0]:
        raise ParameterError(f"{name} is non-finite from its first sample; nothing to plot")
    if not bad.any():
        return a, None
    k = int(np.argmax(bad))
    a = a.copy()
    a[k:] = np.nan
    return a, k


def _time(t: object) -> np.ndarray:
    a = _vector("t", t)
    if a.size > 1 and np.any(np.diff(a) <= 0):
        raise ParameterError("t [s] must be strictly increasing")
    return a


def _matrix(
    name: str, x: object, rows: int, cols: int | None, *, allow_nan: bool = False
) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 2 or a.shape[0] != rows or (cols is not None and a.shape[1] != cols):
        want = f"({rows}, {cols if cols is not None else 'n'})"
        raise ParameterError(f"{name} must have shape {want}, got {a.shape}")
    bad = np.isinf(a) if allow_nan else ~np.isfinite(a)
    if bad.any():
        raise ParameterError(f"{name} has {int(bad.sum())} non-finite values")
    return a


def _support(support: object, n: int) -> np.ndarray:
    s = np.asarray(support).astype(str)
    if s.shape != (n,):
        raise ParameterError(f"support must have shape ({n},) like t, got {s.shape}")
    unknown = sorted(set(np.unique(s)) - set(SUPPORT_PHASES))
    if unknown:
        raise ParameterError(f"support has unknown phases {unknown}; valid: {SUPPORT_PHASES}")
    return s


def _nonempty(name: str, d: object) -> Mapping:
    if not isinstance(d, Mapping) or not d:
        raise ParameterError(f"{name} must be a non-empty dict, got {type(d).__name__} {d!r:.60}")
    return d


def _finish(fig: Figure, out: PathLike | None) -> Figure:
    if out is not None:
        save_figure(fig, Path(out))
    return fig


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index pairs of the runs of True in ``mask`` (stop exclusive)."""
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.diff(m.astype(int))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))


def _shade_support(ax: Axes, t: np.ndarray, support: np.ndarray, *, labels: bool) -> None:
    """Shade the support phases behind the data of ``ax``."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    seen: set[str] = set()
    for phase in SUPPORT_PHASES:
        if phase not in SUPPORT_COLORS:
            continue
        for i0, i1 in _segments(support == phase):
            t1 = t[i1] if i1 < t.size else t[-1] + dt
            label = f"{phase} support" if labels and phase not in seen else None
            seen.add(phase)
            ax.axvspan(t[i0], t1, color=SUPPORT_COLORS[phase], alpha=0.5, lw=0, label=label)


def _deg_axis(ax: Axes, label: str) -> None:
    """A right-hand axis in degrees beside a left-hand axis in radians."""
    sec = ax.secondary_yaxis("right", functions=(np.rad2deg, np.deg2rad))
    sec.set_ylabel(label)


def total_variation(x: np.ndarray) -> float:
    """Sum of |x_k - x_{k-1}| over the samples (torque chattering, [N m] for a torque)."""
    a = np.asarray(x, dtype=float)
    return float(np.abs(np.diff(a)).sum()) if a.size > 1 else 0.0


def at_limit_fraction(tau: np.ndarray, limit_nm: float, *, tol: float = 0.02) -> float:
    """Fraction of samples with |tau| >= (1 - tol) * limit (saturated, e.g. by wind-up)."""
    a = np.asarray(tau, dtype=float)
    return float(np.mean(np.abs(a) >= (1.0 - tol) * limit_nm)) if a.size else 0.0


def rms(x: np.ndarray) -> float:
    """sqrt(mean(x^2))."""
    return float(np.sqrt(np.mean(np.square(np.asarray(x, dtype=float)))))


# -- Fig. 6 ----------------------------------------------------------------------------------
def disturbance_figure(
    t: object,
    coulomb: object,
    viscous: object,
    noise: object,
    total: object | None = None,
    *,
    noise_hold_s: float | None = None,
    zoom_s: float = 0.05,
    title: str = "Disturbance torque on the left ankle pitch",
    out: PathLike | None = None,
) -> Figure:
    """Fig. 6: the disturbance torques [N m] over one step.

    Top: the three components (Coulomb friction F_c sgn(qd), viscous friction, held white noise).
    Middle: their sum (``total``; computed when None). Bottom: the first ``zoom_s`` seconds of the
    noise as a staircase, which shows its hold time T_s (``noise_hold_s``, annotated if given).
    """
    tt = _time(t)
    n = tt.size
    c = _vector("coulomb", coulomb, n)
    v = _vector("viscous", viscous, n)
    w = _vector("noise", noise, n)
    tot = c + v + w if total is None else _vector("total", total, n)
    if not zoom_s > 0:
        raise ParameterError(f"zoom_s [s] must be > 0, got {zoom_s!r}")
    with style_context():
        fig = new_figure(7.0, 6.5)
        ax1, ax2, ax3 = fig.subplots(3, 1)
        ax1.plot(tt, c, color="#d62728", label=f"Coulomb (max |.| {np.abs(c).max():.3g} N m)")
        ax1.plot(tt, v, color="#2ca02c", label=f"viscous (max |.| {np.abs(v).max():.3g} N m)")
        ax1.plot(tt, w, color="#1f77b4", lw=0.6, alpha=0.8, label=f"noise (RMS {rms(w):.3g} N m)")
        ax1.set_ylabel("torque [N m]")
        ax1.set_title(title + ": components")
        ax1.legend(loc="upper right", ncols=3)
        ax2.plot(tt, tot, color="#000000", lw=0.7, label=f"total (RMS {rms(tot):.3g} N m)")
        ax2.set_ylabel("torque [N m]")
        ax2.set_title("total disturbance")
        ax2.legend(loc="upper right")
        zoom = tt <= tt[0] + zoom_s
        ax3.step(tt[zoom], w[zoom], where="post", color="#1f77b4")
        ax3.set_ylabel("noise torque [N m]")
        hold = f", held for T_s = {noise_hold_s * 1e3:.3g} ms" if noise_hold_s else ""
        ax3.set_title(f"band-limited white noise, first {zoom_s * 1e3:.0f} ms{hold}")
        for ax in (ax1, ax2, ax3):
            ax.set_xlabel("time [s]")
    return _finish(fig, out)


# -- Fig. 7 / 8 ------------------------------------------------------------------------------
def response_figure(
    t: object,
    q_ref: object,
    q: object,
    label: str,
    *,
    joint: str = "left ankle pitch",
    out: PathLike | None = None,
) -> Figure:
    """Fig. 7/8: reference and response of a joint under controller ``label``, and the error.

    Angles in rad on the left axis, deg on the right. The title gives the RMS and max error.
    A response that diverges (non-finite ``q``) is drawn up to there, the instant is marked, and
    the errors are over the finite samples.
    """
    tt = _time(t)
    r = _vector("q_ref", q_ref, tt.size)
    y, bad_at = _finite_prefix("q", q, tt.size)
    e = r - y
    ok = np.isfinite(e)
    with style_context():
        fig = new_figure(7.0, 5.0)
        ax1, ax2 = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
        ax1.plot(tt, r, color=REFERENCE_COLOR, ls="--", label="reference (PSO trajectory)")
        ax1.plot(tt, y, color=color_for(label), label=f"response under {label}")
        ax1.set_ylabel("angle [rad]")
        _deg_axis(ax1, "angle [deg]")
        title = (
            f"{joint}, {label}: RMS error {rms(e[ok]):.4g} rad ({rms(e[ok]) * _RAD2DEG:.3g} deg), "
            f"max {np.abs(e[ok]).max():.4g} rad"
        )
        if bad_at is not None:
            ax1.axvline(tt[bad_at], color="#000000", lw=0.8, ls=":", label="non-finite from here")
            title += f"\nnon-finite (diverged) from t = {tt[bad_at]:.3f} s; errors up to there"
        ax1.legend(loc="best")
        ax1.set_title(title)
        ax2.plot(tt, e, color=color_for(label))
        ax2.axhline(0.0, color="#000000", lw=0.5)
        ax2.set_ylabel("error q_d - q [rad]")
        _deg_axis(ax2, "error [deg]")
        ax2.set_xlabel("time [s]")
    return _finish(fig, out)


# -- Fig. 9 ----------------------------------------------------------------------------------
def torque_figure(
    t: object,
    taus: Mapping[str, object],
    *,
    torque_limit_nm: float | None = None,
    joint: str = "left ankle pitch",
    out: PathLike | None = None,
) -> Figure:
    """Fig. 9: the input torque [N m] of one joint under each controller (dict label -> (T,)).

    The legend gives each torque's RMS and total variation (sum |tau_k - tau_{k-1}|, chattering),
    over the finite samples (a diverged run is drawn up to where it diverged).
    A dashed line marks +-``torque_limit_nm`` when given.
    """
    tt = _time(t)
    d = _nonempty("taus", taus)
    series = {str(k): _finite_prefix(f"taus[{k!r}]", v, tt.size) for k, v in d.items()}
    with style_context():
        fig = new_figure(7.0, 3.6)
        ax = fig.subplots()
        for i, (lab, (tau, bad_at)) in enumerate(series.items()):
            fin = tau[:bad_at]
            note = "" if bad_at is None else f", non-finite from {tt[bad_at]:.3f} s"
            ax.plot(
                tt,
                tau,
                color=color_for(lab, i),
                lw=0.8,
                label=f"{lab} (RMS {rms(fin):.3g} N m, TV {total_variation(fin):.3g} N m{note})",
            )
        if torque_limit_nm is not None:
            for sign in (1.0, -1.0):
                ax.axhline(sign * torque_limit_nm, color="#000000", ls=":", lw=0.8)
            ax.text(tt[0], torque_limit_nm, f" limit {torque_limit_nm:g} N m", va="bottom")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("torque [N m]")
        ax.set_title(f"input torque of the {joint}")
        ax.legend(loc="best")
    return _finish(fig, out)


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


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over ``n`` samples along axis 0, ignoring NaN (NaN stays NaN)."""
    a = np.asarray(x, dtype=float)
    if n <= 1:
        return a.copy()
    valid = np.isfinite(a)
    kernel = np.ones(n)

    def conv(c: np.ndarray) -> np.ndarray:
        return np.convolve(c, kernel, mode="same")

    num = np.apply_along_axis(conv, 0, np.where(valid, a, 0.0))
    den = np.apply_along_axis(conv, 0, valid.astype(float))
    out = num / np.maximum(den, 1.0)
    out[~valid] = np.nan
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
    """The PSO best cost per iteration (dict label -> (n_iter,)); log scale when all costs > 0."""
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
        ax.set_ylabel("best cost [-]")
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
        fig = new_figure(max(6.0, 0.45 * len(joints) * max(1, n_c / 2) + 2.0), 3.8)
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
