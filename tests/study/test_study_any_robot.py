"""The study on a robot that is not our DARWIN: presets made for a robot, the disturbance's
scaling, and the whole pipeline on a description read from disk in a process where our DARWIN's
builder cannot be used (so nothing falls back to it)."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
import textwrap
from importlib import resources

import numpy as np
import pytest

from tdcflc.errors import LookupNameError, ParameterError
from tdcflc.gait.replay import DARWIN_WEIGHT_LEG_NM
from tdcflc.robot import darwin, op3
from tdcflc.sim.disturbances import PAPER_DISTURBANCE
from tdcflc.study.declaration import paper_joint
from tdcflc.study.presets import get_preset, whole_body_disturbance
from tdcflc.study.robots import RobotRef, is_shipped


def test_the_paper_joint_is_the_left_ankle_pitch_of_each_robot():
    assert paper_joint() == "l_ankle_pitch"
    assert paper_joint("op3") == "l_ank_pitch"
    p = get_preset("paper-ankle", "op3")
    assert p.test_joints == ("l_ank_pitch",)
    assert set(p.disturbances) == {"l_ank_pitch"} and set(p.spring) == {"l_ank_pitch"}
    # the torque limit setting is the robot's own servo's (the model's actuator range)
    lim = float(op3().torque_limits_nm[op3().joint_index("l_ank_pitch"), 1])
    names = [s.name for s in p.settings]
    assert f"mbar-model-limit{lim:g}" in names and "mbar-model-limit2.5" not in names
    assert p.setting(f"mbar-model-limit{lim:g}").torque_limit_nm == lim
    wb = get_preset("whole-body", "op3")
    assert wb.test_joints == op3().joint_names
    assert wb.features.key_joints[:2] == ("l_hip_roll", "r_hip_roll")


def test_our_darwin_presets_are_those_of_before_robots_were_values():
    p = get_preset("paper-ankle")
    assert p.test_joints == ("l_ankle_pitch",)
    assert p.disturbances["l_ankle_pitch"] == PAPER_DISTURBANCE
    assert p.model_torque_limit_nm == 2.5 and p.design_file == "paper-ankle"
    assert [s.name for s in p.settings] == [
        "mbar-model", "mbar-paper", "mbar-model-limit2.5", "mbar-model-limit6", "noise-1ms",
        "noise-100ms", "relay",
    ]  # fmt: skip
    wb = get_preset("whole-body")
    assert wb.settings[0].torque_limit_nm == 2.5 and len(wb.test_joints) == 24


def test_the_disturbance_scales_by_weight_times_leg_length():
    r = op3()
    scale = r.weight_n * r.leg_geometry.leg_length_m / DARWIN_WEIGHT_LEG_NM
    ref = RobotRef("op3", "weight-leg")
    assert ref.disturbance_scale() == pytest.approx(scale, rel=1e-15)
    d = get_preset("paper-ankle", ref).disturbances["l_ank_pitch"]
    assert d.coulomb_nm == pytest.approx(PAPER_DISTURBANCE.coulomb_nm * scale, rel=1e-15)
    assert d.viscous_nm_s_rad == pytest.approx(PAPER_DISTURBANCE.viscous_nm_s_rad * scale)
    # the noise's standard deviation scales like the torques: its power by the square
    assert d.noise_power == pytest.approx(PAPER_DISTURBANCE.noise_power * scale**2, rel=1e-15)
    assert get_preset("paper-ankle", ref).spring["l_ank_pitch"] == pytest.approx(
        (10.0 * scale, 0.1 * scale)
    )
    w = whole_body_disturbance(scale)
    assert w.coulomb_nm == pytest.approx(0.3 * scale)
    # our DARWIN's factor is one, exactly
    assert RobotRef("darwin", "weight-leg").disturbance_scale() == pytest.approx(1.0, rel=1e-6)


def test_bad_robot_references_are_refused_naming_what_is_valid():
    with pytest.raises(LookupNameError, match="disturbance_scaling 'relative' is unknown"):
        RobotRef("op3", "relative")
    with pytest.raises(ParameterError, match="robot must be"):
        RobotRef(3)
    with pytest.raises(Exception, match="neither a shipped robot"):
        RobotRef("nao").load()


def test_shipped_robots_are_recognised_and_a_changed_one_is_not():
    assert is_shipped(darwin()) and is_shipped(op3())
    renamed = dataclasses.replace(op3(), name="my_op3")
    assert not is_shipped(renamed)


def test_results_robot_entry_names_the_robot_and_its_model_digest():
    j = RobotRef("op3").to_json()
    assert j["name"] == "op3" and len(j["model_sha256"]) == 64
    assert j["description"]["legs"]["left"]["joints"][4] == "l_ank_pitch"
    assert j["disturbance_scale"] == 1.0 and j["n_joints"] == 20


_NO_DARWIN = textwrap.dedent(
    """
    import sys
    import tdcflc.robot.mjcf as mjcf
    import tdcflc.robot.shipped as shipped

    def boom(*a, **k):
        raise RuntimeError("our DARWIN's builder was called")

    mjcf.build_mjcf = boom
    shipped._darwin = boom
    shipped._darwin_default = boom
    from tdcflc.app.main import main
    sys.exit(main(sys.argv[1:]))
    """
)


@pytest.mark.slow
def test_reproduce_on_a_description_from_disk_never_touches_our_darwin(tmp_path):
    """A robot written out as MJCF + TOML under another name (so not a shipped robot), its
    trajectories in the cache folder (as the PSO would leave them), reproduced in a process
    where our DARWIN's builder raises."""
    robot = dataclasses.replace(op3(), name="hand_op3")
    toml = robot.write(tmp_path / "robot")
    from tdcflc.robot.toml_io import load_robot

    read = load_robot(toml)
    cache = tmp_path / "cache"
    cache.mkdir()
    folder = resources.files("tdcflc") / "data" / "trajectories"
    for name in ("one-step", "walk"):
        for ext in ("npz", "json"):
            src = folder / f"op3-{name}.{ext}"
            with resources.as_file(src) as p:
                shutil.copy(p, cache / f"hand_op3-{read.model_sha256[:16]}-{name}.{ext}")
    env = dict(os.environ, TDCFLC_CACHE_DIR=str(cache), MUJOCO_GL="egl")
    out = tmp_path / "run"
    cmd = [
        sys.executable, "-c", _NO_DARWIN, "reproduce", "--quick", "--robot", str(toml),
        "--experiment", "paper-ankle", "--seeds", "2", "--jobs", "1", "--no-render",
        "--no-progress", "--out", str(out),
    ]  # fmt: skip
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert "builder was called" not in proc.stderr + proc.stdout
    results = json.loads((out / "results.json").read_text())
    assert results["robot"]["name"] == "hand_op3"
    assert results["robot"]["model_sha256"] == read.model_sha256
    exp = results["experiments"]["paper-ankle"]
    assert exp["config"]["test_joints"] == ["l_ank_pitch"]
    ctrl = exp["settings"]["mbar-model"]["controllers"]
    tdc = ctrl["tdc"]["joints"]["l_ank_pitch"]["rms_error_rad"]["mean"]
    flc = ctrl["tdc-flc"]["joints"]["l_ank_pitch"]["rms_error_rad"]["mean"]
    assert ctrl["tdc-flc"]["n_complete"] == ctrl["tdc-flc"]["n_runs"] == 2
    assert np.isfinite(tdc) and 0 < flc < tdc  # the compensator helps on this robot too
    assert results["paper_comparison"]["ours"]["joint"] == "l_ank_pitch"
    assert results["study"]["paper_joint"] == "l_ank_pitch"
