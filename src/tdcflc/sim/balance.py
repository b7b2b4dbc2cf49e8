"""Balance check after a run: is the simulated CoP inside the support polygon of the loaded feet?

The polygon is the convex hull of the bottom faces of the sole boxes of the feet that carry load
(logged normal force > 0; each foot's sole geoms ``result.feet``, any robot's, default our
DARWIN's), from :func:`tdcflc.robot.contact.support_polygon` at the logged pose.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from tdcflc.robot.contact import signed_distance_inside, support_polygon
from tdcflc.sim.health import darwin_sole_geoms
from tdcflc.sim.kernels import MARGIN_EVERY
from tdcflc.sim.online import COP_TOLERANCE_M
from tdcflc.sim.result import SimResult


def cop_support_margin(
    model: mujoco.MjModel, result: SimResult, *, every: int = 10, tolerance_m: float = 1e-3
) -> dict:
    """Signed distance [m] of the CoP to the edge of the support polygon of the feet carrying
    any load (> 0 inside), every ``every`` ticks with at least one foot loaded.

    Returns ``{"min_margin_m", "fraction_inside", "n_samples"}``; "inside" allows
    ``tolerance_m`` (1 mm: a CoP on a sole edge, where the box's corner contacts lie, counts as
    inside). NaN / 0 when nothing was measured (a model without feet). A run that kept the
    summary log only gives the check counted as it ran (``result.cop``, at the defaults).
    """
    every = max(1, int(every))
    if result.cop is not None and every == MARGIN_EVERY and tolerance_m == COP_TOLERANCE_M:
        return dict(result.cop)  # counted as the run went (the summary log)
    result.require_logs("cop_support_margin")
    ks = np.arange(0, result.n_done, every)
    force = np.asarray(result.foot_force_n)[ks]
    cop = np.asarray(result.cop_xy)[ks]
    ks = ks[(force > 0).any(axis=1) & np.isfinite(cop).all(axis=1)]  # the samples, in order
    margins = np.full(ks.size, np.nan)
    logged = result.cop_margin_m  # the loop's own, at the poses of its steps (same arithmetic)
    soles = result.feet or darwin_sole_geoms()
    if logged is not None and every == MARGIN_EVERY:
        margins[:] = np.asarray(logged)[ks]
    data = mujoco.MjData(model)
    for i in np.flatnonzero(np.isnan(margins)):
        k = ks[i]
        sides = tuple(
            s for s, fk in zip(("left", "right"), result.foot_force_n[k], strict=True) if fk > 0
        )
        data.qpos[:] = result.qpos[k]
        mujoco.mj_kinematics(model, data)
        poly = support_polygon(model, data, sides, soles=soles)
        margins[i] = signed_distance_inside(poly, result.cop_xy[k])
    if not margins.size:
        return {"min_margin_m": math.nan, "fraction_inside": math.nan, "n_samples": 0}
    m = margins
    return {
        "min_margin_m": float(m.min()),
        "fraction_inside": float(np.mean(m >= -tolerance_m)),
        "n_samples": int(m.size),
    }
