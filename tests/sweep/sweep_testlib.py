"""Shared pieces of the sweep tests: small specs and runs made by hand, without the adapter."""

from __future__ import annotations

import dataclasses

import pyarrow.compute as pc

from tdcflc.study import experiments as ex
from tdcflc.sweep.store import VOLATILE_COLUMNS


def direct_run(setting, controller, seed, *, kp=None, duration_s=None, mbar_scale=1.0):
    """``run_case`` on paper-ankle with the configuration changed by hand (dataclasses.replace),
    the reference the store is checked against; with the summary log, as the rows' runs
    (``rows.execute``), so that the same arithmetic gives the same bits."""
    prep = ex.prepare("paper-ankle", False)
    preset = prep.preset if kp is None else dataclasses.replace(prep.preset, kp=kp)
    options = (
        prep.options
        if duration_s is None
        else dataclasses.replace(prep.options, duration_s=duration_s)
    )
    prep = dataclasses.replace(prep, preset=preset, options=options)
    base = ex.preset_factory(prep.preset)  # run_case's default: the preset's design file

    def factory(name, n, *, mbar, **kw):
        return base(name, n, mbar=mbar * mbar_scale, **kw)

    return ex.run_case(prep, setting, controller, seed, factory=factory, log="summary")


def stable_rows(table) -> list[dict]:
    """The rows without the columns that depend on when and where they ran, by key."""
    keep = [c for c in table.column_names if c not in VOLATILE_COLUMNS]
    t = table.select(keep)
    t = t.take(pc.sort_indices(t, [("key", "ascending")]))
    return t.to_pylist()


def rows_by_key(table) -> dict[str, dict]:
    return {r["key"]: r for r in table.to_pylist()}


def differences(a, b) -> list[tuple[str, str, object, object]]:
    """(key, column, a's value, b's value) wherever two stores' stable rows differ."""
    ra, rb = {r["key"]: r for r in stable_rows(a)}, {r["key"]: r for r in stable_rows(b)}
    out = [(k, "<row>", k in ra, k in rb) for k in sorted(set(ra) ^ set(rb))]
    for k in sorted(set(ra) & set(rb)):
        cols = set(ra[k]) | set(rb[k])
        out += [
            (k[:12], c, ra[k].get(c), rb[k].get(c))
            for c in sorted(cols)
            if ra[k].get(c) != rb[k].get(c)
        ]
    return out


def install_gate(gate_dir: str, rows_dir: str, chunks_only: bool) -> int:
    """Run in each Dask worker (``client.run``): the first task to start anywhere that
    qualifies (after a batch of rows is stored, or holding several runs with ``chunks_only``)
    claims ``gate_dir/claimed`` (O_EXCL: one task in one worker), writes its pid there and
    blocks until ``gate_dir/release`` appears, so the test kills a worker that is in the middle
    of a task, always, and not when a poll happens to catch one. Every other task, and every
    task of a worker started later, runs as usual. Returns the worker's pid."""
    import glob
    import os
    import time

    import tdcflc.sweep.rows as W

    original = W.execute_many
    claimed = os.path.join(gate_dir, "claimed")

    def gated(runs, expected=None):
        ready = len(runs) > 1 if chunks_only else bool(glob.glob(f"{rows_dir}/part-*.parquet"))
        if ready and not os.path.exists(claimed):
            try:
                fd = os.open(claimed + ".tmp", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                pass
            else:
                os.write(fd, f"{os.getpid()}".encode())
                os.close(fd)
                os.rename(claimed + ".tmp", claimed)  # whole, or not there
                deadline = time.monotonic() + 300.0  # a test that never kills must not hang
                while not os.path.exists(os.path.join(gate_dir, "release")):
                    if time.monotonic() > deadline:
                        break
                    time.sleep(0.02)
        return original(runs, expected)

    W.execute_many = gated  # the client's tasks name tdcflc.sweep.rows.execute_many
    return os.getpid()


def wait_for_file(path, what: str, timeout_s: float = 300.0) -> str:
    """The text of ``path`` once it exists (an event the test waits for, with a bound)."""
    import time
    from pathlib import Path

    deadline = time.monotonic() + timeout_s
    p = Path(path)
    while not p.exists():
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} did not happen within {timeout_s:g} s")
        time.sleep(0.02)
    return p.read_text()
