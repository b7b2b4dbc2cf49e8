"""Our closed-form FK against MuJoCo's kinematics of the tdcflc.robot model (catches any
disagreement between the MJCF geometry and robot/dimensions.py)."""

import mujoco
import numpy as np
import pytest

from tdcflc.gait.fk import leg_fk, leg_points
from tdcflc.gait.walking import LEG_INDEX
from tdcflc.robot.model import build_model


@pytest.fixture(scope="module")
def model():
    return build_model(fixed_base=True)


@pytest.mark.parametrize("side", ["left", "right"])
def test_fk_matches_mujoco_bodies_and_sole_site(model, side):
    d = mujoco.MjData(model)
    rng = np.random.default_rng(11)
    s = side[0]
    torso = model.body("torso").id
    for _ in range(50):
        q = rng.uniform([-0.4, -0.4, -1.0, 0.0, -0.9, -0.4], [0.4, 0.4, 0.4, 1.6, 0.5, 0.4])
        d.qpos[:] = 0.0
        d.qpos[LEG_INDEX[side]] = q  # fixed base: qpos[i] = joint i
        mujoco.mj_kinematics(model, d)
        r_t, p_t = d.xmat[torso].reshape(3, 3), d.xpos[torso]

        def in_torso(x, r_t=r_t, p_t=p_t):
            return r_t.T @ (x - p_t)

        pts = leg_points(q, side)
        _, r_ankle = leg_fk(q, side)
        np.testing.assert_allclose(in_torso(d.body(f"{s}_shin").xpos), pts["knee"], atol=1e-9)
        np.testing.assert_allclose(in_torso(d.body(f"{s}_foot").xpos), pts["ankle"], atol=1e-9)
        np.testing.assert_allclose(in_torso(d.site(f"{s}_sole").xpos), pts["sole"], atol=1e-9)
        np.testing.assert_allclose(r_t.T @ d.body(f"{s}_foot").xmat.reshape(3, 3), r_ankle,
                                   atol=1e-9)  # fmt: skip


@pytest.mark.parametrize("name", ["one-step", "walk"])
def test_shipped_files_in_mujoco_have_flat_soles_on_the_floor(name):
    """MuJoCo's kinematics of the stored base pose (w-x-y-z) and joint angles: support soles
    on z = 0 and flat, swing soles above the floor, matching our world-frame FK."""
    from tdcflc.gait.conditions import feet_in_world
    from tdcflc.gait.trajectory import default_trajectory

    tr = default_trajectory(name)
    m = build_model()
    d = mujoco.MjData(m)
    feet = feet_in_world(tr)
    for k in range(0, len(tr), 97):
        d.qpos[:] = np.concatenate([tr.base_pos[k], tr.base_quat[k], tr.q[k]])
        mujoco.mj_kinematics(m, d)
        for side in ("left", "right"):
            site = d.site(f"{side[0]}_sole")
            np.testing.assert_allclose(site.xpos, feet[side]["sole"][k], atol=1e-9)
            np.testing.assert_allclose(site.xmat.reshape(3, 3), np.eye(3), atol=1e-9)
            on_floor = tr.support[k] in (side, "double")
            if on_floor:
                assert abs(site.xpos[2]) < 1e-9
            else:
                assert site.xpos[2] >= 0.0
