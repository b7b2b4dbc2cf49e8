"""The end-of-run summary: verdicts from results.json, one line per experiment, quiet, colour."""

from pathlib import Path

from tdcflc.app.summary import RED, summary_lines


def _results(ratio=0.08, fell=0):
    ctrl = {"n_runs": 2, "n_complete": 2 - fell, "n_fell": fell, "n_diverged": 0, "health": {}}
    return {
        "wall_time_s": 95.0,
        "failed_stages": [],
        "paper_comparison": {
            "paper": {"tdc_rms": 1.4036, "tdc_flc_rms": 0.4531, "ratio": 0.3228},
            "ours": {
                "tdc_rms_rad": {"mean": 0.0068},
                "tdc_flc_rms_rad": {"mean": 0.0068 * ratio},
                "ratio": ratio,
            },
        },
        "frontier": {
            "seeds": list(range(20)),
            "levels": [
                {
                    "tv_ratio": r,
                    "comparisons": {
                        "tdc-flc/tdc-ivf": {"ratio_geometric_mean": 0.93, "ci": [0.9, 0.96]},
                        "tdc-flc/tdc-tsm": {"ratio_geometric_mean": 1.0, "ci": [0.97, 1.03]},
                    },
                }
                for r in (1.1, 1.2)
            ],
        },
        "experiments": {
            "paper-ankle": {
                "settings": {"mbar-model": {"controllers": {"tdc": dict(ctrl)}}},
                "plant": {"nominal": {"failed_targets": []}},
            },
            "whole-body": {
                "settings": {
                    "mbar-model": {
                        "controllers": {
                            "tdc": {**ctrl, "health": {"failed_targets": {"support_loaded": 2}}}
                        }
                    }
                },
                "plant": {"nominal": {"failed_targets": []}},
            },
        },
    }


def test_summary_gives_the_verdicts_failures_health_and_where_the_report_is(tmp_path):
    lines = summary_lines(_results(fell=1), tmp_path)
    assert len(lines) <= 15 and lines[-1] == str(tmp_path)
    assert "ratio 0.08" in lines[1] and lines[1].endswith("reproduced")
    assert any(
        "TDC-IVF" in ln and "FLC better" in ln and "1.2x 0.93 [0.9, 0.96]" in ln for ln in lines
    )
    assert any("TDC-TSM" in ln and "no significant difference" in ln for ln in lines)
    assert "falls/divergences, paper-ankle: mbar-model: tdc fell 1/2" in lines
    assert any(
        ln.startswith("plant health, whole-body") and "support_loaded (all)" in ln for ln in lines
    )
    assert f"report: {Path(tmp_path) / 'report.md'}" in lines
    assert not any("\033[" in ln for ln in lines)


def test_not_reproduced_is_said_and_coloured_on_a_terminal(tmp_path):
    lines = summary_lines(_results(ratio=0.5), tmp_path, colour=True)
    assert any("not reproduced" in ln and RED in ln for ln in lines)


def test_quiet_prints_only_the_folder_and_the_verdicts(tmp_path):
    lines = summary_lines(_results(), tmp_path, quiet=True)
    assert lines[0] == str(tmp_path)
    assert len(lines) == 4  # the paper's ratio and the two matched-chattering comparisons
    assert not any(ln.startswith(("falls", "plant", "report")) for ln in lines)


def test_the_health_line_counts_the_reversal_target_as_report_md_does(tmp_path):
    def with_reversals(rate):
        res = _results()
        h = {
            "failed_targets": {},
            "n_runs": 2,
            "joints": {
                "l_ankle_pitch": {
                    "reversal_rate": {"mean": rate},
                    "reference_reversal_rate": {"mean": 0.0007},
                }
            },
        }
        res["experiments"]["paper-ankle"]["settings"]["mbar-model"]["controllers"]["tdc"][
            "health"
        ] = h
        return res

    # 10 x 0.07 % + 1 % = 1.7 % of ticks is the bound: 11.7 % misses it, 0.1 % does not
    line = next(
        ln
        for ln in summary_lines(with_reversals(0.117), tmp_path)
        if ln.startswith("plant health, paper-ankle")
    )
    assert "missed: mbar-model reversals (all)" in line
    line = next(
        ln
        for ln in summary_lines(with_reversals(0.001), tmp_path)
        if ln.startswith("plant health, paper-ankle")
    )
    assert "every setting meets them" in line
