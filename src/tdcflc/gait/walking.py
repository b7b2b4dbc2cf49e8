"""From the task-space motion to joint angles and the free-base motion (leg IK per sample)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tdcflc.gait.ik import solve_leg_ik
from tdcflc.gait.parameterization import TaskSpaceMotion
from tdcflc.robot.dimensions import DARWIN_LEG, LegGeometry
from tdcflc.robot.joints import LEFT_LEG, N_JOINTS, RIGHT_LEG, joint_indices

LEG_INDEX = {"left": np.array(joint_indices(LEFT_LEG)), "right": np.array(joint_indices(RIGHT_LEG))}


@dataclass(frozen=True, kw_only=True)
class JointMotion:
    """Joint-space motion (T samples) with its time derivatives (finite differences)."""

    t: np.ndarray
    q: np.ndarray
    """(T, 24) [rad], JOINT_NAMES order."""
    qd: np.ndarray
    qdd: np.ndarray
    base_pos: np.ndarray
    """Torso origin in the world (T, 3) [m]."""
    base_vel: np.ndarray
    base_acc: np.ndarray
    base_quat: np.ndarray
    """Torso orientation (T, 4), w-x-y-z (constant: the lean)."""
    reachable: np.ndarray
    """(T,) bool: both feet within reach at that sample."""


def lean_quat(lean_rad: float) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation by ``lean_rad`` about +y."""
    return np.array([np.cos(0.5 * lean_rad), 0.0, np.sin(0.5 * lean_rad), 0.0])


def joint_motion(
    motion: TaskSpaceMotion,
    upper_body_q: np.ndarray,
    *,
    geometry: LegGeometry = DARWIN_LEG,
) -> JointMotion:
    """Solve the leg IK at every sample; hold the other joints at ``upper_body_q`` (24,) [rad]
    (walking condition 4). Derivatives are central differences (2nd order at the ends)."""
    t = motion.t
    n = len(t)
    q = np.tile(np.asarray(upper_body_q, dtype=float).reshape(1, N_JOINTS), (n, 1))
    r_t = motion.torso_rot.T
    foot_rot_in_torso = np.broadcast_to(r_t, (n, 3, 3))  # flat feet: R_foot = I in the world
    ok = np.ones(n, dtype=bool)
    for side in ("left", "right"):
        ankle_in_torso = (motion.ankle_pos[side] - motion.torso_pos) @ r_t.T
        q_leg, reach = solve_leg_ik(ankle_in_torso, foot_rot_in_torso, side, geometry=geometry)
        q[:, LEG_INDEX[side]] = q_leg
        ok &= reach
    dt = float(t[1] - t[0]) if n > 1 else 1.0
    qd = np.gradient(q, dt, axis=0, edge_order=2)
    qdd = np.gradient(qd, dt, axis=0, edge_order=2)
    bv = np.gradient(motion.torso_pos, dt, axis=0, edge_order=2)
    ba = np.gradient(bv, dt, axis=0, edge_order=2)
    quat = np.tile(lean_quat(motion.lean_rad), (n, 1))
    return JointMotion(t=t, q=q, qd=qd, qdd=qdd, base_pos=motion.torso_pos, base_vel=bv,
                       base_acc=ba, base_quat=quat, reachable=ok)  # fmt: skip
