"""The example of using the controllers and the fuzzy engine on your own robot runs and tracks."""

import runpy
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "own_robot_tdc_flc.py"


@pytest.mark.slow
def test_example_runs_and_both_controllers_track(capsys):
    ns = runpy.run_path(str(EXAMPLE))  # defines main() without running it (not __main__)
    rms = ns["main"](seed=0)
    out = capsys.readouterr().out
    assert "tdc-flc  complete" in out and "tdc      complete" in out
    # 0.6 rad swing at 0.5 Hz under friction and noise: both stay within 1 mrad RMS
    assert set(rms) == {"tdc", "tdc-flc"}
    assert all(0 < v < 1e-3 for v in rms.values())
    assert "rho = " in out
