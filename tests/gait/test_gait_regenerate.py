"""The shipped trajectories are what the code makes of their recorded parameters, with the
recorded optimizer settings (no hand-edited file); bad input is refused before any work."""

import numpy as np
import pytest

from tdcflc.app.main import main
from tdcflc.errors import ParameterError
from tdcflc.gait import generate
from tdcflc.gait.cost import CostWeights, GaitProblemSpec
from tdcflc.gait.defaults import DEFAULT_SEED, PLANS, PSO_ITERATIONS, PSO_PARTICLES
from tdcflc.gait.generate import make_trajectory, optimize_gait
from tdcflc.gait.parameterization import PARAM_BOUNDS, PARAM_NAMES, TangoParams, check_bounds
from tdcflc.gait.pso import PSOSettings
from tdcflc.gait.trajectory import ARRAY_KEYS, Trajectory, default_trajectory


@pytest.mark.parametrize("name", ["one-step", "walk"])
def test_shipped_file_is_rebuilt_from_its_recorded_parameters(name):
    tr = default_trajectory(name)
    opt = tr.meta["optimizer"]
    # made by the default command: default seed and PSO settings, the PSO's best point
    assert tr.meta["seed"] == DEFAULT_SEED == opt["seed"]
    assert opt["settings"]["particles"] == PSO_PARTICLES
    assert opt["settings"]["iterations"] == PSO_ITERATIONS
    assert len(opt["history"]) == PSO_ITERATIONS + 1
    assert opt["param_names"] == list(PARAM_NAMES)
    np.testing.assert_array_equal(opt["x"], TangoParams(**tr.meta["params"]).to_vector())
    np.testing.assert_array_equal(tr.meta["param_bounds"], PARAM_BOUNDS)
    again = make_trajectory(TangoParams(**tr.meta["params"]), PLANS[name])
    for k in ARRAY_KEYS:
        if k == "support":
            np.testing.assert_array_equal(again.support, tr.support)
        else:
            # 1e-9 absolute and relative: the file was made with other builds of MuJoCo and
            # numpy, whose last bits differ (the registry's of 22 Dec 2026, MuJoCo 4.2.0:
            # 2.2e-10 rad in the angles, 1e-10 relative in the accelerations; 4.1.0: 1.2e-12);
            # a nanoradian is still six orders below any tracking error here
            np.testing.assert_allclose(getattr(again, k), getattr(tr, k), rtol=1e-9, atol=1e-9)
    assert again.meta["cost_terms"] == pytest.approx(tr.meta["cost_terms"], rel=1e-9)


def test_optimize_refuses_an_existing_output_before_running(tmp_path, monkeypatch, capsys):
    def no_pso(*a, **k):
        raise AssertionError("the PSO must not start")

    monkeypatch.setattr(generate, "optimized_trajectory", no_pso)
    out = tmp_path / "o.npz"
    (tmp_path / "o.json").write_text("{}")  # an earlier result's sidecar
    argv = ["gait", "optimize", "--iterations", "1", "--particles", "3", "--out", str(out)]
    assert main(argv) == 1
    assert "o.json' already exists" in capsys.readouterr().err
    assert main(["gait", "default", "--out", str(out)]) == 1
    assert (tmp_path / "o.json").read_text() == "{}"
    (tmp_path / "o.json").unlink()
    assert main([*argv, "--workers", "0"]) == 1
    assert "--workers" in capsys.readouterr().err


def test_bad_gait_input_is_refused_up_front():
    with pytest.raises(ParameterError, match=r"swing_delay = 0.5 .*\[0.0, 0.5\)"):
        TangoParams(swing_delay=0.5)
    with pytest.raises(ParameterError, match="hip_height_m"):
        TangoParams(hip_height_m=float("nan"))
    b = PARAM_BOUNDS.copy()
    b[6] = [0.0, 0.6]  # a swing delay the parameterization cannot build
    with pytest.raises(ParameterError, match="swing_delay"):
        check_bounds(b)
    with pytest.raises(ParameterError, match="workers"):
        optimize_gait(PLANS["one-step"], seed=1, workers=0)
    with pytest.raises(ParameterError, match="seed"):
        optimize_gait(PLANS["one-step"], seed=1.5)
    with pytest.raises(ParameterError, match="particles must be an int"):
        PSOSettings(particles=2.5)
    with pytest.raises(ParameterError, match="zmp_stride"):
        GaitProblemSpec(zmp_stride=0)
    with pytest.raises(ParameterError, match="dt_s"):
        GaitProblemSpec(dt_s=-0.01)
    with pytest.raises(ParameterError, match="knee"):
        CostWeights(knee=-1.0)


def test_a_failed_save_leaves_nothing_behind(tmp_path, monkeypatch):
    tr = default_trajectory("one-step")

    def broken(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(OSError, match="disk full"):
        tr.save(tmp_path / "t.npz")
    assert list(tmp_path.iterdir()) == []
    monkeypatch.undo()
    tr.save(tmp_path / "t.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.json", "t.npz"]
    assert Trajectory.load(tmp_path / "t.npz").meta["seed"] == DEFAULT_SEED


def test_a_motion_without_zmp_is_penalized_but_never_written(monkeypatch):
    from tdcflc.gait.zmp import InverseDynamicsZMP

    def no_zmp(self, jm, stride=1):
        raise ParameterError("vertical ground force must be > 0 for a ZMP; sample 7 ...")

    monkeypatch.setattr(InverseDynamicsZMP, "of_motion", no_zmp)
    problem = generate.GaitProblem(GaitProblemSpec())
    terms, s = problem.evaluate(TangoParams())
    assert terms.zmp_outside > 1e6 and "sample 7" in s["zmp_error"]
    with pytest.raises(ParameterError, match="have no ZMP"):
        make_trajectory(TangoParams(), PLANS["one-step"])
