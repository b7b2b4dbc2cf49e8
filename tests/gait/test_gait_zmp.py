"""The multibody ZMP (mj_inverse, contacts off) against analytic cases and the stored files."""

import mujoco
import numpy as np
import pytest

from tdcflc.gait.conditions import quat_to_rot
from tdcflc.gait.trajectory import default_trajectory
from tdcflc.gait.zmp import InverseDynamicsZMP, cart_table_zmp, zmp_from_wrench
from tdcflc.robot.model import build_model

G = 9.81


@pytest.fixture(scope="module")
def inv():
    return InverseDynamicsZMP(build_model())


def test_rigid_translation_gives_the_exact_cart_table_zmp(inv):
    """A frozen pose translated with constant acceleration a has no angular momentum, so the
    ZMP is exactly c_xy - (c_z / g) a_xy (and at rest: the CoM projection)."""
    rng = np.random.default_rng(2)
    n = 20
    qpos = np.zeros((n, inv.nq))
    qpos[:, 0:3] = rng.uniform([-0.1, -0.1, 0.25], [0.1, 0.1, 0.33], (n, 3))
    lean = rng.uniform(-0.2, 0.2, n)
    qpos[:, 3] = np.cos(lean / 2)
    qpos[:, 5] = np.sin(lean / 2)  # a rotation about +y
    qpos[:, 7:] = rng.uniform(-0.3, 0.3, (n, 24))
    qvel = np.zeros((n, inv.nv))
    qvel[:, 0:3] = rng.normal(0, 0.2, (n, 3))  # a constant velocity changes nothing
    qacc = np.zeros((n, inv.nv))
    a = rng.normal(0, 1.0, (n, 3))
    qacc[:, 0:3] = a
    zmp, com = inv.zmp(qpos, qvel, qacc)
    g_eff = G + a[:, 2:3]
    expected = com[:, :2] - com[:, 2:3] * a[:, :2] / g_eff
    np.testing.assert_allclose(zmp, expected, atol=1e-9)
    force, _, _ = inv.wrench(qpos, qvel, qacc)
    mass = mujoco.mj_getTotalmass(inv.model)
    np.testing.assert_allclose(force, mass * (a + np.array([0, 0, G])), rtol=1e-9)


def test_cart_table_input_is_checked():
    from tdcflc.errors import ParameterError

    t = np.arange(5) * 1e-3
    with pytest.raises(ParameterError, match="com"):
        cart_table_zmp(t, np.zeros((4, 3)))
    with pytest.raises(ParameterError, match="evenly spaced"):
        cart_table_zmp(np.array([0.0, 1e-3, 3e-3, 4e-3, 5e-3]), np.zeros((5, 3)))
    # a CoM at rest: the ZMP is its projection
    np.testing.assert_allclose(cart_table_zmp(t, np.tile([0.01, -0.02, 0.2], (5, 1))),
                               np.tile([0.01, -0.02], (5, 1)), atol=1e-12)  # fmt: skip


def test_zmp_from_wrench_moves_the_torque_to_the_ground():
    # 10 N straight up through (0.02, -0.01, 0.3) plus a pure torque about x: p_y shifts by n_x/f_z
    f = np.array([[0.0, 0.0, 10.0]])
    n = np.array([[0.5, 0.0, 0.0]])
    p = zmp_from_wrench(np.array([[0.02, -0.01, 0.3]]), f, n)
    np.testing.assert_allclose(p, [[0.02, -0.01 + 0.05]], atol=1e-15)


@pytest.mark.parametrize("name", ["one-step"])
def test_stored_zmp_is_the_inverse_dynamics_of_the_stored_motion(inv, name):
    tr = default_trajectory(name)
    k = np.arange(0, len(tr), 50)
    vel = np.gradient(tr.base_pos, tr.dt, axis=0)
    acc = np.gradient(vel, tr.dt, axis=0)
    z3 = np.zeros((len(k), 3))
    qpos = np.hstack([tr.base_pos[k], tr.base_quat[k], tr.q[k]])
    qvel = np.hstack([vel[k], z3, tr.qd[k]])
    qacc = np.hstack([acc[k], z3, tr.qdd[k]])
    zmp, com = inv.zmp(qpos, qvel, qacc)
    np.testing.assert_allclose(zmp, tr.zmp[k], atol=2e-4)  # differences only from derivatives
    np.testing.assert_allclose(com, tr.com[k], atol=1e-12)
    # the cart-table estimate is close to the multibody ZMP on this slow gait (a few mm)
    ct = cart_table_zmp(tr.t, tr.com)
    assert np.max(np.abs(ct - tr.zmp)) < 0.006
    assert np.allclose(
        quat_to_rot(tr.base_quat[:1])[0] @ [0, 0, 1],
        [
            np.sin(np.deg2rad(tr.meta["params"]["lean_deg"])),
            0,
            np.cos(np.deg2rad(tr.meta["params"]["lean_deg"])),
        ],
    )
