"""The online step planner: where the feet go, a re-plan that leaves the running weight shift
alone, and joint references whose forward kinematics put the feet where the plan says."""

import numpy as np
import pytest

from tdcflc.errors import ParameterError
from tdcflc.robot import darwin
from tdcflc.tango.follower import Intent
from tdcflc.tango.leader import StepClass
from tdcflc.tango.planner import StepPlanner, StepTiming
from tdcflc.tango.sensing import model_with_wrist_sensors


@pytest.fixture(scope="module")
def robot_model():
    robot = darwin()
    return robot, model_with_wrist_sensors(robot)


def _intent(step, side=0, length=0.03, final=False):
    return Intent(step=step, side=side, length_m=length, onset_s=0.0, final=final)


def test_where_the_feet_go(robot_model):
    robot, model = robot_model
    pl = StepPlanner(robot, model, duration_s=20.0)
    w = pl.width_m
    left, right = pl.feet["left"].copy(), pl.feet["right"].copy()
    fwd = pl.add_intent(_intent(StepClass.FORWARD, length=0.03))
    assert fwd.swing == "right"  # even feet: the right foot first
    assert fwd.target == pytest.approx([left[0] + 0.03, left[1] - w, 0.0])
    back = pl.add_intent(_intent(StepClass.BACK, length=0.02))
    assert back.swing == "right"  # the front foot steps back
    assert back.target == pytest.approx([left[0] - 0.02, left[1] - w, 0.0])
    side = pl.add_intent(_intent(StepClass.SIDE, side=1, length=0.025))
    assert side.swing == "left"
    assert side.target[1] == pytest.approx(back.target[1] + w + 0.025)
    close = pl.add_intent(_intent(StepClass.SIDE, side=1, length=0.025))
    assert close.swing == "right"  # spread: the other foot closes in, the pair travels left
    assert close.target[1] == pytest.approx(side.target[1] - w)
    ocho = pl.add_intent(_intent(StepClass.OCHO, side=-1))
    assert ocho.target[2] == pytest.approx(-pl.timing.ocho_yaw_rad)
    assert pl.add_intent(_intent(StepClass.PAUSE)) is None
    starts = [s.start_s for s in pl.steps]
    assert np.diff(starts) == pytest.approx(pl.timing.step_s)  # one after the other
    assert right[1] < left[1]


def test_a_replan_keeps_the_running_weight_shift(robot_model):
    robot, model = robot_model
    pl = StepPlanner(robot, model, duration_s=5.0)
    for _ in range(100):
        pl.advance()
    st = pl.add_intent(_intent(StepClass.FORWARD, length=0.03))
    before = pl._zmp.copy()
    for _ in range(20):  # 0.1 s into the shift
        pl.advance()
    pl.refine(st, _intent(StepClass.FORWARD, length=0.04, final=True))
    after = pl._zmp
    k_land = round((st.start_s + pl.timing.shift_s + pl.timing.swing_s) / pl.period_s)
    assert np.array_equal(before[:k_land], after[:k_land])  # the shift and the swing's ZMP
    # the settle's target moves by half the length change, forward
    assert after[-1, 0] - before[-1, 0] == pytest.approx(0.005, abs=1e-9)
    assert st.target[0] == pytest.approx(pl.feet["left"][0] + 0.04)


def test_the_joint_references_put_the_feet_on_the_plan(robot_model):
    """Forward kinematics of the planned leg angles (MuJoCo's model, through the leg chain)
    against the planned foot positions relative to the torso, during a swing."""
    robot, model = robot_model
    pl = StepPlanner(robot, model, duration_s=5.0)
    pl.advance()
    pl.add_intent(_intent(StepClass.FORWARD, length=0.03))
    tm = pl.timing
    k_mid = round((pl.steps[0].start_s + tm.shift_s + 0.5 * tm.swing_s) / pl.period_s)
    while pl.k_period < k_mid:
        pl.advance()
    t = (pl.k_period - 1) * pl.period_s + np.arange(pl.sub) * pl.dt_s
    com = pl.log_com[-1]
    for s in ("left", "right"):
        pos, _ = pl._foot_path(s, t[:1])
        torso = np.array([*(com - pl.com_offset_xy), 0.0])
        torso[2] = pl.torso_z_m - tm.crouch_m  # the crouch is done after 0.4 s
        p, _ = robot.leg_chain(s).fk(pl.q_chunk[0, pl.leg_cols[s]])
        assert p == pytest.approx(pos[0] - torso, abs=1e-9)
    assert pl._foot_path("right", t[:1])[0][0, 2] > pl.foot_z_m["right"] + 0.01  # it swings
    assert pl.ik_failures == 0


def test_bad_timing_is_refused(robot_model):
    robot, model = robot_model
    with pytest.raises(ParameterError, match="swing_s"):
        StepTiming(swing_s=0.0)
    with pytest.raises(ParameterError, match="period_s"):
        StepPlanner(robot, model, duration_s=1.0, period_s=0.0025, control_dt_s=0.001)


def test_the_rise_profile_and_the_zmp_inset(robot_model):
    """``rise_s``: the swing sole reaches its height (min jerk) in rise_s and holds it;
    ``zmp_inset_m``: the single-support ZMP target moves by exactly that towards the swing
    sole's centre (measured on the ZMP reference during the swing)."""
    robot, model = robot_model
    base = StepPlanner(robot, model, duration_s=4.0,
                       timing=StepTiming(rise_s=None, zmp_inset_m=0.0))  # fmt: skip
    tm = StepTiming(rise_s=0.1, zmp_inset_m=0.015)
    pl = StepPlanner(robot, model, duration_s=4.0, timing=tm)
    for p in (base, pl):
        p.advance()
        p.add_intent(_intent(StepClass.FORWARD, length=0.03))
    st = pl.steps[0]
    lift = st.start_s + tm.shift_s
    z0 = pl.foot_z_m["right"]
    t = lift + np.array([0.0, 0.05, 0.1, 0.25, 0.4, tm.swing_s])
    z = pl._foot_path("right", t)[0][:, 2] - z0
    h = tm.swing_height_m
    assert z == pytest.approx([0.0, 0.5 * h, h, h, h, 0.0], abs=1e-12)  # min_jerk(1/2) = 1/2
    # the bump reaches the same half height later: 64 s^3 (1 - s)^3 = 1/2 at s = 0.3085
    zb = base._foot_path("right", np.array([lift + 0.05]))[0][0, 2] - z0
    assert zb < 0.1 * h
    k = round((lift + 0.2) / pl.period_s)  # inside the swing: the ZMP held at the target
    stance = pl._sole_centre("left", st.stance_pose)
    swing = pl._sole_centre("right", st.start_pose)
    u = (swing - stance) / np.linalg.norm(swing - stance)
    assert base._zmp[k] == pytest.approx(stance, abs=1e-12)
    assert pl._zmp[k] == pytest.approx(stance + 0.015 * u, abs=1e-12)
    with pytest.raises(ParameterError, match="rise_s"):
        StepTiming(rise_s=0.3, swing_s=0.5)
    with pytest.raises(ParameterError, match="zmp_inset_m"):
        StepTiming(zmp_inset_m=-0.01)
