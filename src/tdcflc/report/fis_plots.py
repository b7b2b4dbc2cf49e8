"""Figures of a fuzzy inference system: membership functions (paper Fig. 2) and the control
surface (paper Fig. 3), for any :class:`~tdcflc.fuzzy.MamdaniFIS`.

Figures are drawn on the Agg canvas directly (no pyplot, no global backend change), so this works
headless and inside other programs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from tdcflc.errors import ParameterError
from tdcflc.fuzzy.mamdani import MamdaniFIS


def _check_count(name: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ParameterError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _save(fig: Figure, path: Path, dpi: int) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=dpi)
    return path


def membership_figure(fis: MamdaniFIS) -> Figure:
    """One panel per variable (inputs, then outputs) with every set's membership function."""
    variables = [*fis.inputs, *fis.outputs]
    fig = Figure(figsize=(6.4, 2.1 * len(variables)), layout="constrained")
    axes = fig.subplots(len(variables), 1, squeeze=False)[:, 0]
    letters = "abcdefghijklmnopqrstuvwxyz"
    for i, (ax, var) in enumerate(zip(axes, variables, strict=True)):
        lo, hi = var.range
        x = np.linspace(lo, hi, 2001)
        for name, mf in var.sets:
            y = mf(x)
            (line,) = ax.plot(x, y, lw=1.6)
            k = int(np.argmax(y))
            ax.annotate(
                name,
                (x[k], y[k]),
                xytext=(0, 3),
                textcoords="offset points",
                ha="center",
                va="bottom",
                fontsize=8,
                color=line.get_color(),
            )
        kind = "input" if i < fis.n_inputs else "output"
        ax.set_title(f"({letters[i % 26]}) {kind} {var.name!r}", fontsize=9, loc="left")
        ax.set_xlim(lo, hi)
        ax.set_ylim(0.0, 1.15)
        ax.set_ylabel("membership")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("value (normalised)")
    return fig


def surface_grid(
    fis: MamdaniFIS, *, inputs: tuple[int, int] = (0, 1), output: int = 0, n: int = 101
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The output over an n x n grid of two inputs (the others at their range midpoints)."""
    if fis.n_inputs < 2:
        raise ParameterError(f"a control surface needs 2 inputs; {fis.name!r} has {fis.n_inputs}")
    n = _check_count("n (grid points per axis)", n, 2)
    i, j = inputs
    if not (0 <= i < fis.n_inputs and 0 <= j < fis.n_inputs and i != j):
        raise ParameterError(f"inputs must be two different indices < {fis.n_inputs}, got {inputs}")
    if not 0 <= output < fis.n_outputs:
        raise ParameterError(f"output must be an index < {fis.n_outputs}, got {output}")
    a = np.linspace(*fis.inputs[i].range, n)
    b = np.linspace(*fis.inputs[j].range, n)
    A, B = np.meshgrid(a, b, indexing="xy")
    x = np.tile([0.5 * sum(v.range) for v in fis.inputs], (A.size, 1))
    x[:, i] = A.ravel()
    x[:, j] = B.ravel()
    z = np.asarray(fis.evaluate(x))
    z = z if z.ndim == 1 else z[:, output]
    return A, B, z.reshape(A.shape)


def surface_figure(
    fis: MamdaniFIS, *, inputs: tuple[int, int] = (0, 1), output: int = 0, n: int = 101
) -> Figure:
    """3-D control surface of ``output`` over two inputs (paper Fig. 3)."""
    A, B, Z = surface_grid(fis, inputs=inputs, output=output, n=n)
    fig = Figure(figsize=(6.4, 5.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(A, B, Z, cmap="viridis", linewidth=0, antialiased=True, rcount=n, ccount=n)
    ax.set_xlabel(fis.inputs[inputs[0]].name)
    ax.set_ylabel(fis.inputs[inputs[1]].name)
    ax.set_zlabel(fis.outputs[output].name)
    ax.set_title(f"{fis.name}: control surface ({len(fis.rules)} rules)", fontsize=9)
    ax.view_init(elev=28, azim=-135)
    return fig


def sign_condition_figure(
    fis: MamdaniFIS, *, derr_values: tuple[float, ...] = (-1.0, -0.25, 0.0, 0.5), n: int = 2001
) -> Figure:
    """u(err, derr) - y0 along err for a few derr (y0 = u(0, 0), the "no correction" output),
    with the region shaded where the compensator's sign condition s * fuzzy(s) >= 0 fails
    (fuzzy = -(u - y0): it fails where err * (u - y0) > 0). For two-input FIS like the paper's."""
    if fis.n_inputs != 2:
        raise ParameterError(
            f"the sign-condition figure needs 2 inputs; {fis.name!r} has {fis.n_inputs}"
        )
    n = _check_count("n (points along err)", n, 2)
    e = np.linspace(*fis.inputs[0].range, n)
    y0 = float(np.atleast_1d(fis.evaluate([0.0, 0.0]))[0])
    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for d in derr_values:
        u = np.asarray(fis.evaluate(np.column_stack([e, np.full(n, d)])))
        u = u if u.ndim == 1 else u[:, 0]
        (line,) = ax.plot(e, u - y0, lw=1.4, label=f"{fis.inputs[1].name} = {d:g}")
        bad = e * (u - y0) > 1e-12
        ax.fill_between(e, 0, u - y0, where=bad, color=line.get_color(), alpha=0.25, lw=0)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel(fis.inputs[0].name)
    ax.set_ylabel(f"{fis.outputs[0].name} - {y0:g}")
    ax.set_title(f"{fis.name}: shaded = wrong sign (s * fuzzy(s) < 0)", fontsize=9, loc="left")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def write_fis_figures(
    fis: MamdaniFIS, out_dir: str | Path, *, prefix: str | None = None, dpi: int = 150
) -> list[Path]:
    """Write ``<prefix>_membership.png``, and for >= 2 inputs ``<prefix>_surface.png``; for
    exactly 2 inputs also ``<prefix>_sign.png`` (:func:`sign_condition_figure`)."""
    dpi = _check_count("dpi", dpi, 10)
    out_dir = Path(out_dir)
    prefix = prefix or fis.name
    paths = [_save(membership_figure(fis), out_dir / f"{prefix}_membership.png", dpi)]
    if fis.n_inputs >= 2:
        paths.append(_save(surface_figure(fis), out_dir / f"{prefix}_surface.png", dpi))
    if fis.n_inputs == 2:
        paths.append(_save(sign_condition_figure(fis), out_dir / f"{prefix}_sign.png", dpi))
    return paths
