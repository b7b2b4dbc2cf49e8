"""``tdcflc benchmark`` -> ``--carry-over`` -> ``benchmark-report`` on real runs (a tiny budget):
the carry-over runs no training seed, the report folder holds the summary, the report and the
figure, and the plant's health of the held-out runs comes from the stores."""

import json

import pytest

from tdcflc.app.main import main

TINY = ["--seeds", "2", "--repeats", "2", "--particles", "2", "--iterations", "1",
        "--tv-levels", "1.5", "--n-dense", "3", "--n-boot", "100", "--jobs", "1",
        "--families", "tdc-ivf", "tdc-flc", "--no-progress"]  # fmt: skip


@pytest.mark.slow
def test_benchmark_carry_over_and_report_on_real_runs(tmp_path, capsys):
    a, b = tmp_path / "main.json", tmp_path / "limit.json"
    assert main(["benchmark", *TINY, "--out", str(a)]) == 0
    assert main(["benchmark", "--carry-over", str(a), *TINY, "--out", str(b)]) == 0
    res_a, res_b = (json.loads(p.read_text()) for p in (a, b))
    assert res_b["setting"] == "mbar-model-limit6" and res_b["carried_over_from"]
    assert res_b["wall_time_s"]["tuning"] == 0.0
    # the 6 N m limit acts: the same designs give other scores under it
    assert res_b["tdc"]["tv_nm"] != res_a["tdc"]["tv_nm"]
    out = tmp_path / "report"
    assert main(["benchmark-report", str(a), str(b), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert [s["setting"] for s in summary["settings"]] == ["mbar-model", "mbar-model-limit6"]
    for block in summary["settings"]:
        h = block["health"]
        assert set(h) >= {"tdc", "tdc-ivf", "tdc-flc"}
        # 2 held-out seeds per design: the runs counted are the held-out ones only
        assert h["tdc"]["n_runs"] == 2
        assert 0.0 <= h["tdc-flc"]["stance_loaded_fraction"]["min"] <= 1.0
    assert (out / "benchmark_frontier.png").stat().st_size > 10_000
    assert "## What survives" in (out / "benchmark.md").read_text()
    assert "What survives" not in capsys.readouterr().err
    # a second report into the same folder is refused without --overwrite
    assert main(["benchmark-report", str(a), "--out", str(out)]) != 0
