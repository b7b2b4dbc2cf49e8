"""The summary log (``SimOptions.log="summary"``): the per-joint metrics from running sums
equal the metrics of the full log (numpy's pairwise sums) within 1e-12 relative, the maximum
exactly, on a paper-ankle and a whole-body run; the run itself is the same to the bit."""

from dataclasses import replace

import numpy as np
import pytest

from sim_standins import arm_model, sine_reference
from tdcflc.control import make_controller
from tdcflc.errors import LookupNameError, ParameterError
from tdcflc.metrics import METRIC_NAMES
from tdcflc.sim import PAPER_DISTURBANCE, ClosedLoop, ControlGroup
from tdcflc.sim.balance import cop_support_margin
from tdcflc.sim.health import plant_health
from tdcflc.sim.options import SimOptions
from tdcflc.study import experiments as ex


def _runs(preset: str, controller: str, duration_s: float, setting: str = "mbar-model"):
    prep = ex.prepare(preset, True)
    opts = replace(prep.options, duration_s=duration_s)
    p = ex.Prepared(**{**prep.__dict__, "options": opts})
    return [ex.run_case(p, setting, controller, 3, log=log) for log in ("full", "summary")]


def _same_figures(want, got, path=""):
    """Every number of ``got`` equals ``want``'s: counts, fractions and extremes exactly (the
    same integers divided alike, the same maxima), RMS and TV within 1e-12 relative."""
    if isinstance(want, dict):
        assert want.keys() == got.keys(), path
        for k in want:
            _same_figures(want[k], got[k], f"{path}.{k}")
    elif isinstance(want, list | tuple):
        assert len(want) == len(got), path
        for i, (a, b) in enumerate(zip(want, got, strict=True)):
            _same_figures(a, b, f"{path}[{i}]")
    elif isinstance(want, float) and ("rms" in path or "tv" in path):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0, err_msg=path)
    elif isinstance(want, float) and np.isnan(want):
        assert np.isnan(got), path
    else:
        assert got == want, path


@pytest.mark.slow
@pytest.mark.parametrize(
    ("preset", "controller", "duration_s"),
    [("paper-ankle", "tdc-flc", 2.0), ("whole-body", "tdc-flc", 1.5)],
)
def test_summary_equals_the_full_logs_metrics(preset, controller, duration_s):
    full, summ = _runs(preset, controller, duration_s)
    assert full.summary is None and summ.summary is not None
    assert full.n_done == summ.n_done > 600
    assert full.logged and not summ.logged and summ.q.shape[0] == 0  # no whole logs kept
    assert full.status == summ.status == "complete"
    want, got = full.metrics(), summ.metrics()
    assert set(got) == set(full.joint_names)
    for j in full.joint_names:
        for name in METRIC_NAMES:
            np.testing.assert_allclose(got[j][name], want[j][name], rtol=1e-12, atol=0.0)
        assert got[j]["max_error_rad"] == want[j]["max_error_rad"]
    assert max(v["torque_tv_nm"] for v in want.values()) > 0.0
    assert summ.metrics(full.joint_names[:1]).keys() == {full.joint_names[0]}
    # the plant health and the CoP check counted as the run went: the figures of the logs
    _same_figures(full.health, summ.health)
    assert full.health["joints"] and full.health["swing_clearance_m"]
    prep = ex.prepare(preset, True)
    model = prep.model_by_limit[prep.preset.setting("mbar-model").torque_limit_nm]
    _same_figures(cop_support_margin(model, full), cop_support_margin(model, summ))
    assert cop_support_margin(model, summ)["n_samples"] > summ.n_done // 20
    with pytest.raises(ParameterError, match="plant_health needs the run's whole logs"):
        plant_health(summ, test_joints=(), sole_heights=None, planned_heights_m=None)


@pytest.mark.slow
def test_summary_health_of_a_failing_run_equals_the_full_logs(monkeypatch):
    """A run that ends early (plain TDC at the paper's M-bar = 1 diverges): the counts stop at
    its last tick (whose sole heights the step never logged) as the logs do; windows of 20
    ticks, so that the run (94 ticks) crosses several of them."""
    from tdcflc.sim import loop as loop_module

    monkeypatch.setattr(loop_module, "WINDOW_TICKS", 20)
    full, summ = _runs("paper-ankle", "tdc", 1.5, setting="mbar-paper")
    assert full.status == summ.status == "diverged" and full.n_done == summ.n_done > 60
    assert not summ.logged
    _same_figures(full.health, summ.health)
    _same_figures(full.metrics(), summ.metrics())


def test_log_must_be_full_or_summary():
    with pytest.raises(LookupNameError, match="log 'brief' is unknown"):
        SimOptions(log="brief")
    assert "log" not in SimOptions().to_json()  # the default's JSON is as before
    assert SimOptions(log="summary").to_json()["log"] == "summary"


def _arm_loop(general: bool):
    joints = ("shoulder", "elbow")
    ctl = make_controller("tdc-flc", 2, mbar=0.01, dt_s=1e-3, torque_limit_nm=1.5)
    loop = ClosedLoop(
        arm_model(),
        sine_reference(joints, duration_s=0.5),
        [ControlGroup(joints=joints, controller=ctl)],
        rng=np.random.default_rng(2),
        disturbances={"shoulder": PAPER_DISTURBANCE},
        options=SimOptions(log="summary"),
    )
    if general:
        loop._tables = None  # the general path (a controller the kernel does not know)
    return loop


def test_summary_is_the_same_on_both_paths_and_in_steps():
    one = _arm_loop(False)
    assert one.compiled
    a = one.run()
    gen = _arm_loop(True)
    while gen.advance(37):  # in pieces, on the general path
        pass
    b = gen.result()
    assert a.summary == b.summary  # the same sums of the same rows, to the bit
    full = {j: a.metrics()[j] for j in a.joint_names}
    a.summary = None
    for j in a.joint_names:
        for name in METRIC_NAMES:
            np.testing.assert_allclose(full[j][name], a.metrics()[j][name], rtol=1e-12, atol=0)


def test_summary_windows_in_pieces_equal_the_full_logs(monkeypatch):
    """Windows of 50 ticks, the run advanced 37 ticks at a time (window ends fall inside and
    between the calls): the same sums and counts as one run() of the whole logs."""
    from tdcflc.sim import loop as loop_module
    from tdcflc.sim.online import HealthWatch

    monkeypatch.setattr(loop_module, "WINDOW_TICKS", 50)
    prep = ex.prepare("paper-ankle", True)
    prep = ex.Prepared(**{**prep.__dict__, "options": replace(prep.options, duration_s=0.35)})
    full = ex.run_case(prep, "mbar-model", "tdc-flc", 5, log="full")
    loop = ex.loop_case(prep, "mbar-model", "tdc-flc", 5, log="summary")
    loop.watch_health(
        HealthWatch(
            test_joints=tuple(prep.preset.test_joints),
            sole_heights=prep.sole_heights,
            planned_heights_m=prep.planned_sole_heights,
            friction_nm={
                j: d.coulomb_nm
                for j, d in prep.preset.disturbances_for("mbar-model").items()
                if d.sticks
            },
            targets=prep.health_targets,
        )
    )
    while loop.advance(37):
        pass
    summ = loop.result()
    assert not summ.logged and summ.n_done == full.n_done == 350
    _same_figures(full.metrics(), summ.metrics())
    _same_figures(full.health, loop.health(summ))
    with pytest.raises(ParameterError, match="before the first tick"):
        loop.watch_health(loop._online.watch)
