"""The results.json checker finds what departs from tdcflc.results/1, and only that."""

import copy
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from test_report_markdown import synthetic_results

from tdcflc.report.markdown import render_report
from tdcflc.report.schema import problems


def test_synthetic_results_conform():
    assert problems(synthetic_results()) == []


def test_null_joints_mean_no_complete_run():
    res = synthetic_results()
    res["experiments"]["paper-ankle"]["settings"]["mbar-paper"]["controllers"]["tdc"]["joints"] = (
        None
    )
    assert problems(res) == []


def test_each_kind_of_departure_is_named():
    res = copy.deepcopy(synthetic_results())
    del res["wall_time_s"]
    res["quick"] = "yes"
    ctrl = res["experiments"]["paper-ankle"]["settings"]["mbar-model"]["controllers"]
    ctrl["tdc"]["n_fell"] = 5  # 3 complete + 5 fell > 3 runs
    ctrl["tdc-flc"]["joints"]["l_ankle_pitch"]["torque_tv_nm"] = {"mean": float("nan"), "std": 0}
    del ctrl["tdc-ivf"]["failures"]
    ctrl["tdc-tsm"]["failures"] = [{"seed": 1, "reason": "fell"}]
    found = problems(res)
    where = "experiments.paper-ankle.settings.mbar-model.controllers"
    assert "wall_time_s: missing" in found
    assert "quick: must be bool, got str" in found
    assert any(p.startswith(f"{where}.tdc: n_complete + n_fell") for p in found)
    assert any(
        p.startswith(f"{where}.tdc-flc.joints.l_ankle_pitch.torque_tv_nm.mean") for p in found
    )
    assert f"{where}.tdc-ivf.failures: must be a list" in found
    assert f"{where}.tdc-tsm.failures[0]: missing time_s, joint" in found
    assert len(found) == 6
    # the report still renders and says so
    text = render_report(res)
    assert "results.json departs from schema tdcflc.results/1 in 6 place(s)" in text
