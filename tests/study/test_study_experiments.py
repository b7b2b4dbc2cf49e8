"""Contract tests over every preset x controller, on a short horizon of the shipped trajectories."""

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from tdcflc.errors import LookupNameError, ParameterError
from tdcflc.sim.options import SimOptions
from tdcflc.study import experiments as ex

HORIZON_S = 0.25


@pytest.fixture(scope="module", params=ex.PRESET_NAMES)
def short(request):
    p = ex.prepare(request.param, True)
    return dataclasses.replace(p, options=SimOptions(duration_s=HORIZON_S))


@pytest.mark.parametrize("controller", ex.controller_names())
def test_every_controller_runs_deterministically_with_finite_metrics(short, controller):
    a = ex.run_case(short, "mbar-model", controller, 11)
    b = ex.run_case(short, "mbar-model", controller, 11)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.tau_applied, b.tau_applied)
    # on the model M-bar every controller keeps the robot up (the Monte Carlo of both presets:
    # no failure in mbar-model, docs/study.md), so a failure here is a bug, not an outcome
    assert a.complete, a.failure
    assert a.n_done == round(HORIZON_S / 1e-3)
    for joint, m in a.metrics(short.preset.test_joints).items():
        assert all(math.isfinite(v) for v in m.values()), (joint, m)
        assert 0 < m["rms_error_rad"] < 0.1 and m["rms_torque_nm"] > 0, (joint, m)


def test_same_seed_same_noise_for_every_controller(short):
    noises = [ex.run_case(short, "mbar-model", c, 5).noise for c in ("tdc", "tdc-flc")]
    np.testing.assert_array_equal(noises[0], noises[1])


def test_tdc_keeps_the_robot_up_on_the_model_mbar(short):
    r = ex.run_case(short, "mbar-model", "tdc", 0)
    assert r.complete
    assert short.mbar_rho < 1.0  # the stability tool's worst spectral radius


def test_paper_mbar_diverges_on_the_ankle():
    """M-bar = 1 is ~120x the ankle's one-step inertia: the TDE loop is unstable. The sticking
    friction holds the ankle for a while (0.24-0.34 s on seeds 0, 1), then it runs away."""
    p = dataclasses.replace(ex.prepare("paper-ankle", True), options=SimOptions(duration_s=1.0))
    r = ex.run_case(p, "mbar-paper", "tdc", 0)
    assert r.status == "diverged" and r.failure.joint == "l_ankle_pitch"
    assert r.failure.time_s < 0.5


def test_paper_ankle_model_has_the_paper_joint_properties():
    p = ex.prepare("paper-ankle", True)
    q0 = p.reference.q[0, p.reference.column("l_ankle_pitch")]
    for limit, model in p.model_by_limit.items():
        j = model.joint("l_ankle_pitch")
        assert model.jnt_stiffness[j.id] == 10.0
        assert model.qpos_spring[j.qposadr[0]] == pytest.approx(q0)  # about the operating angle
        assert model.dof_damping[j.dofadr[0]] == 0.1
        assert model.dof_frictionloss[j.dofadr[0]] == 0.0
        act = next(a for a in range(model.nu) if model.actuator_trnid[a, 0] == j.id)
        if limit is None:
            assert model.actuator_ctrllimited[act] == 0
        else:
            assert tuple(model.actuator_ctrlrange[act]) == (-limit, limit)
        other = model.joint("r_knee_pitch")
        assert model.jnt_stiffness[other.id] == 0.0


def test_one_step_response_matches_the_inverse_mass_matrix_when_airborne():
    """Without contacts (and joint friction, off in whole-body), A_d is the joint block of M^-1."""
    from tdcflc.robot.inertia import one_step_response

    p = ex.prepare("whole-body", True)
    model = p.model_by_limit[2.5]
    qpos = p.initial_qpos.copy()
    qpos[2] += 0.5  # lift clear of the floor
    joints = ("l_ankle_pitch", "l_knee_pitch")
    A = one_step_response(model, qpos, np.zeros(model.nv), joints)
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    mujoco.mj_forward(model, d)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, M)
    dofs = [model.joint(j).dofadr[0] for j in joints]
    # implicitfast adds the joint damping implicitly: (M + dt D)^-1
    Md = M + model.opt.timestep * np.diag(model.dof_damping)
    np.testing.assert_allclose(A, np.linalg.inv(Md)[np.ix_(dofs, dofs)], rtol=2e-3)


def test_model_mbar_comes_from_states_with_the_support_foot_on_the_floor():
    """Every sampled state has its planned support foot(s) in contact; the stance ankle's
    one-step inertia there is ~1.3-4x the contact-free 0.0054 kg m^2 of the first version."""
    p = ex.prepare("paper-ankle", True)
    d = p.mbar_derivation
    assert d.sample_times_s.size > 100
    for code, (nl, nr) in zip(d.support, d.contacts, strict=True):
        feet = {1: (nl,), 2: (nr,)}.get(int(code), (nl, nr))
        assert min(feet) >= 1
    assert d.one_step_inertia.min() >= 0.0054 * 0.95
    assert np.median(d.one_step_inertia) > 1.3 * 0.0054
    assert p.mbar_model[0] == pytest.approx(d.mbar[0]) and d.rho < 1.0


def test_mbar_derivation_refuses_a_state_without_contact():
    from tdcflc.errors import SimulationError
    from tdcflc.sim.mbar import derive_mbar_in_contact

    p = ex.prepare("paper-ankle", True)
    model = p.model_by_limit[None]
    qpos = p.initial_qpos.copy()
    qpos[2] += 0.05  # 5 cm above the floor
    z = np.zeros(model.nv)
    with pytest.raises(SimulationError, match="no contact"):
        derive_mbar_in_contact(
            model, qpos[None], z[None], np.zeros((1, model.nu)), np.array([1]), np.array([0.5]),
            ("l_ankle_pitch",), margin=0.25,
        )  # fmt: skip


def test_model_mbar_ignores_joint_friction_loss():
    """docs/references.md R4: the one-step responses are taken with friction loss off, so the
    same states on a model with friction loss zeroed by hand give the same M-bar; with friction
    loss on, the response differs (so the check can fail)."""
    from tdcflc.robot.inertia import one_step_response
    from tdcflc.sim.mbar import derive_mbar_in_contact

    p = ex.prepare("paper-ankle", True)
    model = p.model_by_limit[2.5]
    assert model.dof_frictionloss.max() > 0.0
    bare = model.__copy__()
    bare.dof_frictionloss[:] = 0.0
    qpos = p.initial_qpos[None]
    z = np.zeros((1, model.nv))
    c = np.zeros((1, model.nu))
    args = (qpos, z, c, np.array([3]), np.array([0.0]), p.preset.test_joints)
    a = derive_mbar_in_contact(model, *args, margin=0.25)
    b = derive_mbar_in_contact(bare, *args, margin=0.25)
    np.testing.assert_allclose(a.mbar, b.mbar, rtol=1e-9)
    on = one_step_response(model, qpos[0], z[0], ("r_knee_pitch",), frictionloss_off=False)
    off = one_step_response(model, qpos[0], z[0], ("r_knee_pitch",))
    assert not np.allclose(on, off, rtol=1e-4)


def test_pd_baseline_uses_the_stiff_servo_gains_and_make_controller_keeps_its_default():
    from tdcflc.control import make_controller

    p = ex.prepare("paper-ankle", True)
    mb = p.mbar_model
    pd = ex.default_controller_factory(
        "pd",
        1,
        mbar=mb,
        dt_s=1e-3,
        kp=100.0,
        kd=20.0,
        torque_limit_nm=None,
        pd_gains=p.preset.pd_gains,
    )
    assert p.preset.pd_gains == (20.0, 0.5)
    np.testing.assert_allclose(pd.kp, 20.0)
    np.testing.assert_allclose(pd.kd, 0.5)
    soft = make_controller("pd", 1, mbar=mb, dt_s=1e-3)  # documented default: Mbar Kp, Mbar Kd
    np.testing.assert_allclose(soft.kp, mb * 100.0)
    np.testing.assert_allclose(soft.kd, mb * 20.0)
    with pytest.raises(ParameterError, match="pd_gains"):
        make_controller("pd", 1, mbar=mb, dt_s=1e-3, pd_gains=(20.0,))
    # on a short horizon the servo-gain PD tracks within the servo's typical error (< 0.1 rad)
    r = ex.run_case(
        dataclasses.replace(p, options=SimOptions(duration_s=0.25)), "mbar-model", "pd", 0
    )
    assert r.complete
    assert r.metrics(["l_ankle_pitch"])["l_ankle_pitch"]["rms_error_rad"] < 0.1


def test_unknown_names_are_refused():
    p = ex.prepare("paper-ankle", True)
    with pytest.raises(LookupNameError, match="mbar-model"):
        ex.run_case(p, "mbar-huge", "tdc", 0)
    with pytest.raises(LookupNameError, match="tdc-flc"):
        ex.run_case(p, "mbar-model", "lqr", 0)
    with pytest.raises(LookupNameError, match="paper-ankle"):
        ex.get_preset("moonwalk")
    with pytest.raises(ParameterError, match="seed"):
        ex.run_case(p, "mbar-model", "tdc", -1)


def test_logged_cop_and_foot_forces_match_the_contact_forces():
    """The runner's sensor-based CoP equals the CoP of MuJoCo's contact forces (robot.contact)."""
    from tdcflc.robot import centre_of_pressure
    from tdcflc.sim.contact import ContactProbe

    p = ex.prepare("whole-body", True)
    model = p.model_by_limit[2.5]
    probe = ContactProbe(model, SimOptions())
    assert probe.enabled and probe.sensor_adr is not None
    data = mujoco.MjData(model)
    data.qpos[:] = p.initial_qpos
    for _ in range(200):  # settle on both feet
        mujoco.mj_step(model, data)
    cop, force = np.zeros(2), np.zeros(2)
    phase = probe.measure(model, data, cop, force)
    ref_cop, total, per_foot = centre_of_pressure(model, data)
    assert phase == 3
    np.testing.assert_allclose(cop, ref_cop, atol=1e-6)  # [m]
    np.testing.assert_allclose(
        force, [per_foot["left"]["force_n"], per_foot["right"]["force_n"]], rtol=1e-6
    )
    assert force.sum() == pytest.approx(total, rel=1e-6)
    # the compiled path the loop uses gives the same numbers
    from tdcflc.sim.kernels import contacts_into

    C = np.full((1, 5), np.nan)
    contacts_into(0, data.sensordata, np.array(probe.sensor_adr, dtype=np.int64), 1.0, C)
    np.testing.assert_allclose(C[0, 0:2], cop, atol=1e-12)
    np.testing.assert_allclose(C[0, 2:4], force, atol=1e-12)
    assert C[0, 4] == phase
