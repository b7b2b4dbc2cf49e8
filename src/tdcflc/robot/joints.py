"""The joint names of the 24-DOF humanoid: one list, in one place, used everywhere.

Names say the side, the joint and its axis. The order is the order of the MJCF joints
(after the free joint), of the actuators, and of the columns of every trajectory file.

Axis convention (zero pose: legs straight, arms hanging, head level): every ``*_roll`` joint
turns about +x (forward), every ``*_pitch`` about +y (left), every ``*_yaw`` about +z (up), on
both sides (no mirror signs). So a positive knee angle is flexion on both legs, and a mirrored
posture has equal pitch angles and opposite roll and yaw angles on the two sides.
"""

from __future__ import annotations

from typing import Final

LEG_JOINTS: Final = ("hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll")
"""The six leg joints, from the pelvis down (DARWIN-OP order)."""

ARM_JOINTS: Final = ("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow_pitch", "wrist_yaw")
"""The five arm joints: DARWIN-OP's three plus the paper's two added (shoulder and wrist yaw)."""

NECK_JOINTS: Final = ("neck_yaw", "neck_pitch")

LEFT_LEG: Final = tuple(f"l_{j}" for j in LEG_JOINTS)
RIGHT_LEG: Final = tuple(f"r_{j}" for j in LEG_JOINTS)
LEFT_ARM: Final = tuple(f"l_{j}" for j in ARM_JOINTS)
RIGHT_ARM: Final = tuple(f"r_{j}" for j in ARM_JOINTS)

JOINT_NAMES: Final[tuple[str, ...]] = LEFT_LEG + RIGHT_LEG + LEFT_ARM + RIGHT_ARM + NECK_JOINTS
"""All 24 hinge joints, in model order."""

N_JOINTS: Final = len(JOINT_NAMES)

UPPER_BODY: Final = LEFT_ARM + RIGHT_ARM + NECK_JOINTS
"""Joints that hold the embrace posture during the tango walk (walking condition 4)."""

ADDED_JOINTS: Final = ("l_shoulder_yaw", "l_wrist_yaw", "r_shoulder_yaw", "r_wrist_yaw")
"""The four joints the paper adds to DARWIN-OP's 20 for embracing a partner."""

if N_JOINTS != 24:  # module invariant, checked at import
    raise ImportError(f"expected 24 joints, found {N_JOINTS}")


def joint_index(name: str) -> int:
    """Index of ``name`` in :data:`JOINT_NAMES`; a clear error lists the valid names."""
    try:
        return JOINT_NAMES.index(name)
    except ValueError:
        from tdcflc.errors import LookupNameError

        raise LookupNameError(
            f"joint {name!r} is unknown; valid joints: {', '.join(JOINT_NAMES)}"
        ) from None


def joint_indices(names: tuple[str, ...] | list[str]) -> list[int]:
    """Indices of several joints, in the order given."""
    return [joint_index(n) for n in names]
