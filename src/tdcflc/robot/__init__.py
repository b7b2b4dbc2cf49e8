"""The DARWIN-OP-based 24-DOF humanoid, built in code as MJCF."""

from tdcflc.robot.contact import centre_of_pressure, sole_sensor_cop, support_polygon
from tdcflc.robot.joints import JOINT_NAMES, N_JOINTS, joint_index
from tdcflc.robot.model import (
    build_mjcf,
    build_model,
    dof_index,
    embrace_joint_qpos,
    joint_dof_indices,
    joint_qpos_indices,
    key_qpos,
    qpos_index,
)
from tdcflc.robot.params import ContactParams, RobotParams

__all__ = [
    "JOINT_NAMES",
    "N_JOINTS",
    "ContactParams",
    "RobotParams",
    "build_mjcf",
    "build_model",
    "centre_of_pressure",
    "dof_index",
    "embrace_joint_qpos",
    "joint_dof_indices",
    "joint_index",
    "joint_qpos_indices",
    "key_qpos",
    "qpos_index",
    "sole_sensor_cop",
    "support_polygon",
]
