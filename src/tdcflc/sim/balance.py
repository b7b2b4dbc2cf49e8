"""Balance check after a run: is the simulated CoP inside the support polygon of the loaded feet?

The polygon is the convex hull of the sole boxes of the feet that carry load (measured support
phase), from :func:`tdcflc.robot.contact.support_polygon` at the logged pose.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from tdcflc.sim.runner import SimResult

_SIDES = {1: ("left",), 2: ("right",), 3: ("left", "right")}


def cop_support_margin(model: mujoco.MjModel, result: SimResult, *, every: int = 10) -> dict:
    """Signed distance [m] of the CoP to the support polygon's edge (> 0 inside), every
    ``every`` ticks with at least one foot loaded.

    Returns ``{"min_margin_m", "fraction_inside", "n_samples"}`` (NaN / 0 when nothing was
    measured, e.g. a model without feet).
    """
    from tdcflc.robot.contact import signed_distance_inside, support_polygon

    data = mujoco.MjData(model)
    margins = []
    for k in range(0, result.n_done, max(1, int(every))):
        phase = int(result.support_measured[k])
        cop = result.cop_xy[k]
        if phase not in _SIDES or not np.all(np.isfinite(cop)):
            continue
        data.qpos[:] = result.qpos[k]
        mujoco.mj_kinematics(model, data)
        poly = support_polygon(model, data, _SIDES[phase])
        margins.append(signed_distance_inside(poly, cop))
    if not margins:
        return {"min_margin_m": math.nan, "fraction_inside": math.nan, "n_samples": 0}
    m = np.asarray(margins)
    return {
        "min_margin_m": float(m.min()),
        "fraction_inside": float(np.mean(m >= 0.0)),
        "n_samples": int(m.size),
    }
