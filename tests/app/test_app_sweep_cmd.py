"""``tdcflc sweep run | status | report | params``, and a client killed mid-sweep."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tdcflc.app.main import main
from tdcflc.sweep import ResultStore, load_spec

SPEC = """
name = "cli"
preset = "paper-ankle"
settings = ["mbar-model"]
controllers = ["tdc", "tdc-ivf"]
seeds = [0, 1]
[grid]
"correction.ivf_gain" = [30.0, 300.0]
"sim.duration_s" = 0.3
"""


def _write(tmp_path: Path, text: str = SPEC) -> Path:
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


def test_run_status_report_and_params(tmp_path, capsys):
    spec = _write(tmp_path)
    out = tmp_path / "store"
    assert main(["sweep", "run", str(spec), "--out", str(out), "--dry-run"]) == 0
    assert "6 runs in the spec, 0 were stored, 0 ran" in capsys.readouterr().out
    assert not out.exists()
    rc = main(
        [
            "sweep",
            "run",
            str(spec),
            "--out",
            str(out),
            "--executor",
            "processes",
            "--workers",
            "2",
            "--batch-rows",
            "2",
        ]
    )
    captured = capsys.readouterr()
    assert rc == 0 and "6 runs in the spec, 0 were stored, 6 ran (6 complete)" in captured.out
    assert "sweep: 6/6 run (100 %)" in captured.err and "failed=0" in captured.err
    # batches of at most 2 rows (a batch is also written when 10 s pass, so a slow first run,
    # a cold numba cache, makes a batch of one: the count of files is not fixed)
    import pyarrow.parquet as pq

    files = ResultStore(out).files()
    assert len(files) >= 3 and sum(pq.read_metadata(f).num_rows for f in files) == 6
    assert all(pq.read_metadata(f).num_rows <= 2 for f in files)
    assert main(["sweep", "status", str(out), "--spec", str(spec)]) == 0
    status = capsys.readouterr().out
    assert (
        f"6 rows in {len(files)} batches" in status
        and "paper-ankle / mbar-model / tdc-ivf: 4 complete" in status
    )
    assert "6 runs, 6 stored, 0 missing" in status
    assert main(["sweep", "report", str(out)]) == 0
    report = (out / "report" / "report.md").read_text()
    assert "## Paired ratios to tdc" in report and "`correction.ivf_gain`" in report
    assert (out / "report" / "frontier.png").stat().st_size > 1000
    assert (out / "report" / "rms_error_rad_vs_correction.ivf_gain.png").exists()
    assert main(["sweep", "params"]) == 0
    assert "correction.slope_per_s" in capsys.readouterr().out


def test_bad_input_is_a_clear_error_and_exit_code_1(tmp_path, capsys):
    bad = _write(tmp_path, SPEC.replace("seeds = [0, 1]", "seeds = [0, 1]\nsede = 3"))
    assert main(["sweep", "run", str(bad), "--out", str(tmp_path / "s")]) == 1
    assert "key 'sede' is unknown" in capsys.readouterr().err
    assert main(["sweep", "status", str(tmp_path / "nowhere")]) == 1
    assert "is not a sweep store" in capsys.readouterr().err


@pytest.mark.slow
def test_a_progress_line_names_the_dashboard_of_the_embedded_cluster(tmp_path, capsys):
    pytest.importorskip("distributed")
    spec = _write(tmp_path, SPEC.replace('"correction.ivf_gain" = [30.0, 300.0]', ""))
    assert main(["sweep", "run", str(spec), "--out", str(tmp_path / "s"), "--workers", "2"]) == 0
    err = capsys.readouterr().err
    assert "executor: dask (LocalCluster on 127.0.0.1, 2 worker processes" in err
    assert "dashboard: http://127.0.0.1:" in err


@pytest.mark.slow
def test_a_client_killed_mid_sweep_resumes_and_runs_only_the_missing_rows(tmp_path):
    spec = _write(
        tmp_path,
        'name = "kill"\npreset = "paper-ankle"\nsettings = ["mbar-model"]\n'
        'controllers = ["tdc"]\nseeds = { start = 0, count = 40 }\n',
    )  # the whole step, ~0.2 s a run: 40 runs outlast the kill
    out = tmp_path / "store"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "tdcflc",
            "sweep",
            "run",
            str(spec),
            "--out",
            str(out),
            "--workers",
            "2",
            "--batch-rows",
            "2",
            "--no-progress",
        ],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if len(list((out / "rows").glob("part-*.parquet"))) >= 2:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep ended before the client could be killed"
        os.killpg(proc.pid, signal.SIGKILL)  # the client, its cluster and its workers
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    _wait_gone(proc.pid)
    kept = ResultStore(out).table()
    n_kept = kept.num_rows
    assert 0 < n_kept < 40  # some rows written (batches of <= 2 rows, or 10 s), some not
    o = main(
        [
            "sweep",
            "run",
            str(spec),
            "--out",
            str(out),
            "--executor",
            "processes",
            "--workers",
            "2",
            "--no-progress",
        ]
    )
    assert o == 0
    t = ResultStore(out).table()
    keys = t.column("key").to_pylist()
    assert len(keys) == len(set(keys)) == 40 == len(load_spec(spec).expand())
    before = {r["key"]: r["finished_utc"] for r in kept.to_pylist()}
    after = {r["key"]: r["finished_utc"] for r in t.to_pylist()}
    assert all(after[k] == v for k, v in before.items())  # the stored rows were not run again
    ran = [k for k in after if k not in before]
    assert len(ran) == 40 - n_kept


def _wait_gone(pgid: int) -> None:
    """No process of the killed session is left behind."""
    import psutil

    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        left = []
        for p in psutil.process_iter(["pid"]):
            try:
                if os.getpgid(p.pid) == pgid:
                    left.append(p)
            except (ProcessLookupError, psutil.Error):
                pass
        if not left:
            return
        time.sleep(0.1)
    for p in left:
        p.kill()
    raise AssertionError(f"processes of the killed sweep were left: {[p.pid for p in left]}")


@pytest.mark.slow
def test_sigterm_writes_the_rows_held_then_stops(tmp_path):
    """A batch system's stop (SIGTERM) is Ctrl-C: the rows done are written before exit."""
    import re
    import threading

    spec = _write(
        tmp_path,
        'preset = "paper-ankle"\nsettings = ["mbar-model"]\ncontrollers = ["tdc"]\n'
        "seeds = { start = 0, count = 40 }\n",
    )
    out = tmp_path / "store"
    proc = subprocess.Popen(
        [sys.executable, "-m", "tdcflc", "sweep", "run", str(spec), "--out", str(out),
         "--executor", "serial", "--batch-rows", "1000", "--batch-seconds", "1000"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if any(re.match(r"sweep: [1-9]\d*/40", x) for x in list(lines)):
            break  # progress lines every 10 %: some runs are done, none written yet
        time.sleep(0.05)
    assert proc.poll() is None and not list((out / "rows").glob("part-*.parquet"))
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    reader.join(timeout=10)
    assert proc.returncode == 130 and any("interrupted" in x for x in lines)
    assert 4 <= ResultStore(out).table().num_rows < 40


def _corrupt(path: Path, how: str) -> None:
    data = path.read_bytes()
    path.write_bytes(
        {"truncated": data[: len(data) // 2], "empty": b"", "garbage": b"\x89" * 64}[how]
    )


@pytest.mark.slow
@pytest.mark.parametrize("how", ["truncated", "empty", "garbage"])
def test_a_corrupt_batch_file_is_named_and_repair_keeps_every_good_row(tmp_path, capsys, how):
    spec = _write(tmp_path)
    out = tmp_path / "store"
    run = ["sweep", "run", str(spec), "--out", str(out), "--executor", "serial", "--no-progress"]
    assert main([*run, "--batch-rows", "2"]) == 0
    capsys.readouterr()
    before = {r["key"]: r["finished_utc"] for r in
              ResultStore(out).table(["key", "finished_utc"]).to_pylist()}  # fmt: skip
    bad = ResultStore(out).files()[1]
    lost = set(pq_keys(bad))
    _corrupt(bad, how)
    corrupted = bad.read_bytes()
    for cmd in (["sweep", "status", str(out)], ["sweep", "report", str(out)], run):
        assert main(cmd) == 1, cmd
        err = capsys.readouterr().err
        assert f"tdcflc: error: {bad}: unreadable batch file" in err, (cmd, err)
        assert f"tdcflc sweep repair {out}" in err and "Traceback" not in err
    assert main(["sweep", "repair", str(out)]) == 0
    assert f"quarantined {out / 'quarantine' / bad.name}" in capsys.readouterr().out
    assert (out / "quarantine" / bad.name).read_bytes() == corrupted  # kept as found
    assert main(["sweep", "status", str(out)]) == 0
    assert "4 rows in 2 batches" in capsys.readouterr().out
    assert main(run) == 0
    assert "6 runs in the spec, 4 were stored, 2 ran" in capsys.readouterr().out
    after = {r["key"]: r["finished_utc"] for r in
             ResultStore(out).table(["key", "finished_utc"]).to_pylist()}  # fmt: skip
    assert set(after) == set(before)
    assert {k: v for k, v in after.items() if k not in lost} == {
        k: v for k, v in before.items() if k not in lost
    }  # the good rows were not run again


def pq_keys(path: Path) -> list[str]:
    import pyarrow.parquet as pq

    return pq.read_table(path, columns=["key"]).column("key").to_pylist()


def test_an_empty_store_json_is_named_and_repair_writes_it_again(tmp_path, capsys):
    from tdcflc.sweep.store import ResultStore as Store

    out = tmp_path / "store"
    with Store(out, write=True) as st:
        st.write([{"key": "a", "preset": "paper-ankle", "setting": "s", "controller": "tdc",
                   "seed": 0, "status": "complete"}])  # fmt: skip
    (out / "store.json").write_text("")
    spec = _write(tmp_path)
    run = ["sweep", "run", str(spec), "--out", str(out), "--executor", "serial"]
    for cmd in (["sweep", "status", str(out)], ["sweep", "report", str(out)], run):
        assert main(cmd) == 1, cmd
        err = capsys.readouterr().err
        assert f"tdcflc: error: {out / 'store.json'}: the sweep store's marker is empty" in err
    assert main(["sweep", "repair", str(out)]) == 0
    assert "1 rows in 1 readable batches, 0 quarantined" in capsys.readouterr().out
    assert main(["sweep", "status", str(out)]) == 0
    assert "1 rows in 1 batches" in capsys.readouterr().out
    (out / "store.json").write_text('{"schema": "something-else/1"}')
    assert main(["sweep", "repair", str(out)]) == 1  # another kind of store: never rewritten
    assert "is not 'tdcflc.sweep-store/1'" in capsys.readouterr().err
    assert main(["sweep", "repair", str(tmp_path / "nowhere")]) == 1
    assert "is not a sweep store to repair" in capsys.readouterr().err


def test_the_commands_executor_names_are_the_engines():
    from tdcflc.app.sweep_cmd import EXECUTOR_NAMES
    from tdcflc.sweep.executors import EXECUTORS

    assert EXECUTOR_NAMES == EXECUTORS
