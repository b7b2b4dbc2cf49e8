"""Each walking and cost condition, measured on the shipped trajectories by FK of the stored
joint angles (independently of the parameterization that built them)."""

import numpy as np
import pytest

from tdcflc.gait.conditions import feet_in_world, walking_conditions, zmp_margin
from tdcflc.gait.parameterization import GaitPlan, TangoParams, build_motion
from tdcflc.gait.trajectory import default_trajectory

ZMP_MARGIN_M = 0.010
KNEE_MARGIN_DEG = 10.0


@pytest.fixture(scope="module", params=["one-step", "walk"])
def shipped(request):
    tr = default_trajectory(request.param)
    return tr, walking_conditions(tr)


def test_condition_1_torso_leaned_forward_and_vertical_in_the_coronal_plane(shipped):
    tr, c = shipped
    assert tr.meta["params"]["lean_deg"] > 1.0  # leaned forward "to some degree"
    assert c["c1.max |torso pitch - lean| [deg]"] <= 0.1
    assert c["c1.max |torso roll| [deg]"] <= 0.1


def test_condition_2_swing_leg_parallel_to_support_leg(shipped):
    _, c = shipped
    assert c["c2.max |coronal angle L - R| [deg]"] <= 0.5


def test_condition_3_swing_foot_flat_and_above_the_ground(shipped):
    tr, c = shipped
    assert c["c3.max foot tilt [deg]"] <= 0.5
    assert c["c3.min sole height, both feet [m]"] >= -1e-9
    assert c["c3.swing sole above ground inside swing"]
    feet = feet_in_world(tr)
    for side, other in (("left", "right"), ("right", "left")):
        m = tr.support == other
        if np.any(m):  # it really lifts: at least 5 mm at the top of the swing
            assert feet[side]["sole"][m, 2].max() > 0.005


def test_condition_4_upper_body_holds_the_embrace(shipped):
    _, c = shipped
    assert c["c4.max upper-body change [rad]"] == 0.0


def test_cost_condition_1_knees_positive_with_margin(shipped):
    tr, c = shipped
    assert c["k1.min knee angle [deg]"] >= KNEE_MARGIN_DEG
    assert np.all(tr.q[:, [3, 9]] > 0.0)


def test_cost_condition_3_zmp_inside_the_support_polygon_with_margin(shipped):
    tr, _ = shipped
    margin = zmp_margin(tr)
    assert margin.shape == (len(tr),)
    assert margin.min() >= ZMP_MARGIN_M


def test_zmp_margin_detects_a_zmp_outside():
    tr = default_trajectory("one-step")
    moved = type(tr)(**{**tr.__dict__, "zmp": tr.zmp + np.array([0.0, 0.2])})
    assert zmp_margin(moved).min() < -0.05


def test_conditions_are_measured_not_assumed():
    """A gait with the swing foot not at the coronal-parallel position is detected."""
    p = TangoParams()
    m = build_motion(p, GaitPlan())
    assert np.all(m.ankle_pos["left"][:, 2] >= 0.0335 - 1e-15)
    tr = default_trajectory("one-step")
    q = tr.q.copy()
    q[:, 7] += 0.02  # tilt the right hip roll by 1.1 deg everywhere
    bad = type(tr)(**{**tr.__dict__, "q": q})
    assert walking_conditions(bad)["c2.max |coronal angle L - R| [deg]"] > 0.5
    assert walking_conditions(bad)["c3.max foot tilt [deg]"] > 0.5


def test_shipped_joint_angles_stay_inside_the_model_joint_limits(shipped):
    """MuJoCo would clamp a planned angle beyond a joint limit; none comes within 0.1 rad."""
    from tdcflc.robot.joints import JOINT_NAMES
    from tdcflc.robot.model import build_model

    tr, _ = shipped
    m = build_model()
    lim = np.array([m.jnt_range[m.joint(j).id] for j in JOINT_NAMES])
    assert np.all(tr.q >= lim[:, 0] + 0.1) and np.all(tr.q <= lim[:, 1] - 0.1)
