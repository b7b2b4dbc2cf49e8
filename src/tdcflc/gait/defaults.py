"""Default plans, PSO settings and seeds of the shipped trajectories (docs/gait.md)."""

from __future__ import annotations

from tdcflc.errors import LookupNameError
from tdcflc.gait.parameterization import GaitPlan, GaitTiming

ONE_STEP = GaitPlan(name="one-step", n_steps=1, step_length_m=0.05, close_last=False,
                    end="support", timing=GaitTiming())  # fmt: skip
"""The paper's step: 5 cm, from left-foot support to right-foot support (3.0 s in all)."""

WALK = GaitPlan(name="walk", n_steps=7, step_length_m=0.05, close_last=True, end="centre",
                timing=GaitTiming())  # fmt: skip
"""Six 5 cm steps and a closing step (feet together), alternating, ending centred at rest."""

PLANS = {"one-step": ONE_STEP, "walk": WALK}

DEFAULT_SEED = 20261212
PSO_PARTICLES = 24
PSO_ITERATIONS = 40


def plan_by_name(name: str) -> GaitPlan:
    """The default plan ``"one-step"`` or ``"walk"``."""
    try:
        return PLANS[name]
    except KeyError:
        raise LookupNameError(f"gait {name!r} is unknown; valid: {', '.join(PLANS)}") from None
