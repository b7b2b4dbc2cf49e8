"""The compiled tick (one compiled call per tick) against the general path (each controller's
torque() from Python), and the pieces it rests on: MuJoCo's constraint arrays read through
mjData's own pointers, and numba's cache depending on the files the kernel calls."""

import subprocess
import sys
import textwrap

import mujoco
import numpy as np
import pytest

from sim_standins import StandinTDC, arm_model, sine_reference
from tdcflc.control import TDC, LinearCorrection, controller_names, make_controller
from tdcflc.control.registry import BENCHMARK_NAMES, BUILTIN_NAMES
from tdcflc.control.variants import VariantTDC
from tdcflc.sim import PAPER_DISTURBANCE, ClosedLoop, ControlGroup, JointDisturbance
from tdcflc.sim.options import SimOptions
from tdcflc.sim.reference import Reference
from tdcflc.sim.servo import PDServo, ServoGains
from tdcflc.sim.tick import efc_pointer_words, friction_rows

JOINTS = ("shoulder", "elbow")
LOGS = ("q", "qd", "tau_cmd", "tau_applied", "coulomb", "viscous", "noise", "s", "correction",
        "qpos", "cop_xy", "foot_force_n", "support_measured")  # fmt: skip


def _reference(duration_s=0.6):
    ref = sine_reference(JOINTS, duration_s=duration_s)
    T = ref.t_s.size
    sup = np.array(["double"] * (T // 3) + ["left"] * (T // 3) + ["double"] * (T - 2 * (T // 3)))
    ff = 0.01 * np.sin(np.arange(T) * 0.01)[:, None] * np.ones((1, 2))
    return Reference(t_s=ref.t_s, joint_names=JOINTS, q=ref.q, qd=ref.qd, qdd=ref.qdd,
                     support=sup, tau_ff_nm=ff)  # fmt: skip


def _loop(shoulder, elbow=None, *, limit=None, seed=4, general=False, reference=None):
    """The shoulder under ``shoulder``, the elbow under ``elbow`` (default: the servo with
    feed-forward); sticking friction and noise on the shoulder, explicit friction on the elbow."""
    elbow = elbow if elbow is not None else PDServo(1, ServoGains(inertia_ff_kg_m2=0.002))
    groups = [
        ControlGroup(joints=("shoulder",), controller=shoulder, reset_on_support_change=True),
        ControlGroup(joints=("elbow",), controller=elbow, feedforward=True),
    ]
    dist = {
        "shoulder": PAPER_DISTURBANCE,
        "elbow": JointDisturbance(coulomb_nm=0.02, coulomb_model="explicit", viscous_nm_s_rad=0.01,
                                  noise_power=1e-6),
    }  # fmt: skip
    loop = ClosedLoop(arm_model(limit_nm=limit), reference or _reference(), groups,
                      rng=np.random.default_rng(seed), disturbances=dist)  # fmt: skip
    if general:
        loop._tables = None  # the general path, as for a controller the kernel does not know
    return loop


def _make(name):
    return make_controller(name, 1, mbar=0.01, dt_s=1e-3, torque_limit_nm=1.5, pd_gains=(20.0, 0.5))


@pytest.mark.parametrize("name", BUILTIN_NAMES)
def test_every_builtin_controller_runs_compiled_and_equals_the_general_path_bit_for_bit(name):
    fast, slow = _loop(_make(name)), _loop(_make(name), general=True)
    assert fast.compiled and not slow.compiled
    a, b = fast.run(), slow.run()
    assert a.status == b.status == "complete" and a.n_done == b.n_done == fast.n_ticks
    for log in LOGS:
        np.testing.assert_array_equal(getattr(a, log), getattr(b, log), err_msg=log)
    assert np.any(a.coulomb[:, 0] != 0.0)  # the friction constraint's torque was read
    if name != "pd":
        assert np.any(a.s[:, 0] != 0.0)
    # the controllers' own state is where their own torque() calls leave it
    c_fast, c_slow = fast._groups[0][0], slow._groups[0][0]
    np.testing.assert_array_equal(c_fast.s, c_slow.s)
    np.testing.assert_array_equal(c_fast.last_correction, c_slow.last_correction)


@pytest.mark.parametrize("name", ("tdc-pwl", "tdc-asmc", "tdc-pntsm"))
def test_the_benchmark_controllers_run_compiled_and_equal_the_general_path_bit_for_bit(name):
    """TDC-PWL, TDC-ASMC (whose adaptive gain is state) and TDC-PNTSM (which reads e and ed)
    on the compiled tick: the same logs, torques and metrics as their own torque() calls, and
    the correction's state where those calls leave it."""
    assert name in BENCHMARK_NAMES
    fast, slow = _loop(_make(name)), _loop(_make(name), general=True)
    assert fast.compiled and not slow.compiled
    a, b = fast.run(), slow.run()
    assert a.status == b.status == "complete" and a.n_done == b.n_done == fast.n_ticks
    for log in LOGS:
        np.testing.assert_array_equal(getattr(a, log), getattr(b, log), err_msg=log)
    assert a.metrics() == b.metrics()
    assert np.any(a.correction[:, 0] != 0.0)  # the correction acted
    c_fast, c_slow = fast._groups[0][0].correction, slow._groups[0][0].correction
    for attr in ("gain", "_next", "errors"):
        if getattr(c_slow, attr, None) is not None:
            np.testing.assert_array_equal(getattr(c_fast, attr), getattr(c_slow, attr))
    if name == "tdc-asmc":  # the gain adapted (state committed tick by tick)
        assert not np.array_equal(c_fast.gain, c_fast.kmin)


def test_state_corrections_under_a_plain_tdc_take_the_general_path():
    """ASMC's gain is committed and PNTSM's e handed over by VariantTDC only: under a plain TDC
    the kernel would not behave as its torque() does, so the general path runs it."""
    for name in ("tdc-asmc", "tdc-pntsm"):
        ctl = _make(name)
        assert type(ctl) is VariantTDC and _loop(ctl).compiled
        plain = TDC(0.01, 100.0, 20.0, 1e-3, correction=type(ctl.correction)(*ctl.correction._v),
                    n=1)  # fmt: skip
        assert not _loop(plain).compiled


def test_the_compiled_tick_saturates_as_the_general_path_and_steps_tick_by_tick_alike():
    a = _loop(_make("tdc-flc"), limit=0.05)
    whole = _loop(_make("tdc-flc"), limit=0.05, general=True).run()
    while a.step():  # one tick per call: the state is sensed at the start of the next call
        pass
    r = a.result()
    assert np.max(np.abs(r.tau_applied[:, 0])) == pytest.approx(0.05)
    for log in LOGS:
        np.testing.assert_array_equal(getattr(r, log), getattr(whole, log), err_msg=log)


def test_a_refused_tick_ends_both_paths_at_the_same_tick_and_joint():
    ref = _reference(0.3)
    qd = ref.qd.copy()
    qd[120:, 0] = 1e308  # the shoulder's K_D ed overflows from 0.12 s: the controller refuses
    bad = Reference(t_s=ref.t_s, joint_names=JOINTS, q=ref.q, qd=qd, qdd=ref.qdd,
                    support=ref.support, tau_ff_nm=ref.tau_ff_nm)  # fmt: skip
    for name in ("tdc", "tdc-tsm", "tdc-flc", "tdc-asmc", "tdc-pntsm"):
        fast_loop, slow_loop = _loop(_make(name), reference=bad), _loop(_make(name), reference=bad,
                                                                         general=True)  # fmt: skip
        fast, slow = fast_loop.run(), slow_loop.run()
        assert fast.status == slow.status == "diverged", name
        assert fast.failure == slow.failure and fast.failure.joint == "shoulder"
        assert "non-finite" in fast.failure.reason
        assert fast.failure.time_s == pytest.approx(0.120)
        for log in LOGS:
            np.testing.assert_array_equal(getattr(fast, log), getattr(slow, log), err_msg=log)
        corr = fast_loop._groups[0][0].correction, slow_loop._groups[0][0].correction
        if name == "tdc-asmc":  # the refused tick committed no gain on either path
            np.testing.assert_array_equal(corr[0].gain, corr[1].gain)


class _Gamma:
    """Gamma s, written out here: a correction the kernel does not know."""

    def __init__(self, gain):
        self.gain = gain

    def bind(self, n, dt_s):
        self.n = n

    def compute(self, s, ds, out):
        np.multiply(self.gain, s, out=out)


def test_a_correction_from_outside_runs_the_general_path_with_the_same_numbers():
    known = _loop(TDC(0.01, 100.0, 20.0, 1e-3, correction=LinearCorrection(25.0), n=1))
    outside = _loop(TDC(0.01, 100.0, 20.0, 1e-3, correction=_Gamma(25.0), n=1))
    standin = _loop(StandinTDC(1, mbar=0.01, dt_s=1e-3))
    assert known.compiled and not outside.compiled and not standin.compiled
    a, b = known.run(), outside.run()
    for log in LOGS:
        np.testing.assert_array_equal(getattr(a, log), getattr(b, log), err_msg=log)
    assert standin.run().status == "complete"


def test_a_tdc_subclass_is_not_taken_for_a_tdc():
    class Louder(TDC):
        def torque(self, *args, **kw):
            return 2.0 * super().torque(*args, **kw)

    assert not _loop(Louder(0.01, 100.0, 20.0, 1e-3, n=1)).compiled


def test_the_constraint_rows_are_read_through_mjdatas_own_pointers():
    """The word offsets found once point at MuJoCo's efc arrays after every step, wherever the
    arena put them (the number of contacts moves them)."""
    from tdcflc.sim.tick import _addr, _word

    loop = _loop(_make("tdc"))
    d = loop.data
    words = efc_pointer_words(d)
    assert words is not None
    moved = set()
    for _ in range(50):
        mujoco.mj_step(loop.model, d)
        got = [_word(int(d._address) + 8 * w) for w in words]
        assert got == [_addr(d.efc_type), _addr(d.efc_id), _addr(d.efc_force)]
        moved.add(got[2])
        rows = friction_rows(d, loop._fdof)
        assert np.all(d.efc_type[rows] == mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)
        np.testing.assert_array_equal(d.efc_id[rows], loop._fdof)
    assert "tdc-flc" in controller_names()


def test_the_pointer_words_follow_mujocos_own_description_of_mjdata():
    """The offsets are MuJoCo's field order (mujoco.introspect, of the installed version),
    anchored at the qpos pointer's word: not a guess from the pointers' values."""
    from tdcflc.sim import tick as T

    layout = T.mjdata_pointer_layout()
    assert layout is not None and layout["efc_id"] == layout["efc_type"] + 1
    d = _loop(_make("tdc")).data
    words = efc_pointer_words(d)
    w_qpos = words[0] - layout["efc_type"]
    assert T._word(int(d._address) + 8 * w_qpos) == T._addr(d.qpos)
    assert words == tuple(w_qpos + layout[f] for f in ("efc_type", "efc_id", "efc_force"))


def test_a_wrong_layout_falls_back_loudly_to_the_general_path(monkeypatch):
    """Offsets that do not hold the arrays' addresses (another MuJoCo's field order) are never
    used: a warning, the general path, the same run."""
    from tdcflc.sim import tick as T

    compiled = _loop(_make("tdc"))
    assert compiled.compiled
    want = compiled.run()
    wrong = {k: v + 3 for k, v in T.mjdata_pointer_layout().items()}
    monkeypatch.setattr(T, "mjdata_pointer_layout", lambda: wrong)
    monkeypatch.setattr(T, "_efc_words_cache", [])
    monkeypatch.setattr(T, "_warned", set())
    with pytest.warns(RuntimeWarning, match="general path"):
        loop = _loop(_make("tdc"))
    assert not loop.compiled
    got = loop.run()
    for name in LOGS:
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)


@pytest.mark.slow
def test_the_kernel_cache_is_renewed_when_a_file_it_calls_changes(tmp_path):
    """numba alone would serve the caller's stale machine code from the cache after the
    callee's file changed (it stamps the caller's own file only)."""
    (tmp_path / "dep.py").write_text(
        "import numba\n@numba.njit(cache=True)\ndef f():\n    return 1\n"
    )
    (tmp_path / "mod.py").write_text(textwrap.dedent("""
        import numba, dep
        from tdcflc.sim._njit_cache import cache_with_dependencies
        CACHE = cache_with_dependencies(__file__, [dep.__file__])
        @numba.njit(cache=CACHE)
        def g():
            return dep.f() + 10
    """))  # fmt: skip
    run = [sys.executable, "-c", "import mod; print(mod.g())"]

    def value():
        out = subprocess.run(run, cwd=tmp_path, capture_output=True, text=True, check=True)
        return int(out.stdout.strip())

    assert value() == 11
    assert value() == 11  # from the cache
    (tmp_path / "dep.py").write_text(
        "import numba\n@numba.njit(cache=True)\ndef f():\n    return 2\n"
    )
    assert value() == 12


@pytest.mark.slow
def test_the_feet_logged_from_the_steps_are_what_mujoco_computes_for_the_logged_poses():
    """Sole heights and the CoP's support margin come from the kinematics MuJoCo did inside each
    step; the same functions applied afterwards to the logged poses give the same numbers."""
    import dataclasses

    from tdcflc.robot.contact import signed_distance_inside, support_polygon
    from tdcflc.sim.balance import cop_support_margin
    from tdcflc.sim.kernels import MARGIN_EVERY
    from tdcflc.study import experiments as ex

    prep = dataclasses.replace(ex.prepare("whole-body", True), options=SimOptions(duration_s=0.4))
    r = ex.run_case(prep, "mbar-model", "tdc-flc", 3)
    model = prep.model_by_limit[prep.preset.setting("mbar-model").torque_limit_nm]
    assert r.feet == (("l_sole",), ("r_sole",)) and not np.isnan(r.sole_height_m).any()
    np.testing.assert_array_equal(r.sole_height_m, prep.sole_heights(r.qpos))
    d = mujoco.MjData(model)
    sampled = 0
    for k in range(r.n_done):
        loaded = tuple(
            s for s, f in zip(("left", "right"), r.foot_force_n[k], strict=True) if f > 0
        )
        if k % MARGIN_EVERY or not loaded or not np.all(np.isfinite(r.cop_xy[k])):
            assert np.isnan(r.cop_margin_m[k])
            continue
        d.qpos[:] = r.qpos[k]
        mujoco.mj_kinematics(model, d)
        assert r.cop_margin_m[k] == signed_distance_inside(
            support_polygon(model, d, loaded), r.cop_xy[k]
        )
        sampled += 1
    assert sampled == r.n_done // MARGIN_EVERY
    recomputed = cop_support_margin(model, dataclasses.replace(r, cop_margin_m=None))
    assert cop_support_margin(model, r) == recomputed and recomputed["n_samples"] == sampled


def test_health_and_cop_check_are_the_same_from_either_path():
    import dataclasses

    from tdcflc.sim.balance import cop_support_margin
    from tdcflc.sim.health import plant_health
    from tdcflc.study import experiments as ex

    prep = dataclasses.replace(ex.prepare("whole-body", True), options=SimOptions(duration_s=0.3))
    model = prep.model_by_limit[prep.preset.setting("mbar-model").torque_limit_nm]
    runs = []
    for general in (False, True):
        loop = ex.loop_case(prep, "mbar-model", "tdc-ivf", 6)
        if general:
            loop._tables = None
        runs.append(loop.run())
    assert np.isnan(runs[1].sole_height_m).all() and not np.isnan(runs[0].sole_height_m).any()
    kw = {"test_joints": prep.preset.test_joints, "sole_heights": prep.sole_heights,
          "planned_heights_m": prep.planned_sole_heights}  # fmt: skip
    assert plant_health(runs[0], **kw) == plant_health(runs[1], **kw)
    assert cop_support_margin(model, runs[0]) == cop_support_margin(model, runs[1])
