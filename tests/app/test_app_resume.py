"""``tdcflc reproduce --resume``: a run killed mid-Monte Carlo is continued from the rows its
``sweep/`` store kept; those runs are not run again and the run completes."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from test_app_signals import session_processes

from tdcflc.app.main import main
from tdcflc.sweep import ResultStore

ARGS = ["reproduce", "--quick", "--experiment", "paper-ankle", "--jobs", "2", "--no-render",
        "--no-progress"]  # fmt: skip


def test_resume_without_an_unfinished_folder_is_refused_before_any_work(tmp_path, capsys):
    assert main([*ARGS, "--resume", "--out", str(tmp_path / "run")]) == 1
    assert "nothing to resume" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no folder, no lock left
    os.chdir(tmp_path)
    assert main([*ARGS, "--resume"]) == 1
    assert "no unfinished run folder" in capsys.readouterr().err


@pytest.mark.slow
def test_a_killed_reproduce_resumes_its_monte_carlo_from_the_stored_rows(tmp_path):
    out = tmp_path / "run"
    rows = tmp_path / "run.partial" / "sweep" / "rows"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    p = subprocess.Popen([sys.executable, "-m", "tdcflc", *ARGS, "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                         start_new_session=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 300.0
        # the figure runs' batch, then the Monte Carlo's first (every 10 s)
        while len(list(rows.glob("part-*.parquet"))) < 2:
            assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
            time.sleep(0.1)
    finally:
        for pid in session_processes(p.pid):
            os.kill(pid, signal.SIGKILL)
        p.wait()
        t0 = time.monotonic()  # until every process that held the run's lock is gone
        while session_processes(p.pid) and time.monotonic() - t0 < 10.0:
            time.sleep(0.05)
    assert session_processes(p.pid) == set()
    assert not out.exists()
    before = {r["key"]: r["finished_utc"] for r in
              ResultStore(rows.parent).table(["key", "finished_utc"]).to_pylist()}  # fmt: skip
    assert len(before) >= 5
    assert main([*ARGS, "--resume", "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["failed_stages"] == []
    assert any(f"{len(before)} runs stored in sweep/ are not run again" in m
               for m in results["messages"])  # fmt: skip
    after = ResultStore(out / "sweep").table(["key", "finished_utc"]).to_pylist()
    assert len({r["key"] for r in after}) == len(after) > len(before)  # each run once
    kept = {r["key"]: r["finished_utc"] for r in after if r["key"] in before}
    assert kept == before  # the stored runs were not run again
    entries = results["experiments"]["paper-ankle"]
    assert entries  # the summaries come from every row, old and new
