"""Argentine-tango walking: leg IK, multibody ZMP, the tango parameterization and its PSO.

Public API::

    from tdcflc.gait import Trajectory, default_trajectory, leg_ik, leg_fk
    traj = default_trajectory("one-step")            # the shipped 5 cm step (1 ms samples)
    traj = optimized_trajectory(ONE_STEP, seed=1)    # regenerate it with the PSO
"""

from tdcflc.gait.defaults import ONE_STEP, WALK, plan_by_name
from tdcflc.gait.fk import leg_fk
from tdcflc.gait.generate import make_trajectory, optimize_gait, optimized_trajectory
from tdcflc.gait.ik import leg_ik, solve_leg_ik
from tdcflc.gait.parameterization import GaitPlan, GaitTiming, TangoParams, build_motion
from tdcflc.gait.pso import PSOResult, PSOSettings, pso_minimize
from tdcflc.gait.trajectory import Trajectory, default_trajectory

__all__ = [
    "ONE_STEP",
    "WALK",
    "GaitPlan",
    "GaitTiming",
    "PSOResult",
    "PSOSettings",
    "TangoParams",
    "Trajectory",
    "build_motion",
    "default_trajectory",
    "leg_fk",
    "leg_ik",
    "make_trajectory",
    "optimize_gait",
    "optimized_trajectory",
    "plan_by_name",
    "pso_minimize",
    "solve_leg_ik",
]
