"""Run a sweep into a store: plan, skip what is stored, execute, write rows in batches.

1. the spec is read and validated, and every run resolved (its key computed) before anything
   starts: a bad spec costs no cluster;
2. the store is opened as its one writer; the runs whose key it holds are skipped (resume);
3. the executor (Dask by default) runs the rest; rows are written in atomic batches every
   ``batch_rows`` rows or ``batch_seconds`` seconds, and whatever is pending is written when the
   sweep stops for any reason short of the process being killed (then at most one batch of runs
   is lost, and runs again on the next call);
4. one progress bar (done, failed, ETA); the Dask dashboard's address when there is one.

:class:`SweepSession` keeps the store and the executor for several specs in turn (what
:class:`tdcflc.sweep.pool.EnginePool` runs ``tdcflc tune``'s PSO batches on); :func:`run_sweep`
is a session of one spec.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from tdcflc.errors import ClusterError, ParameterError
from tdcflc.progress import progress_bar
from tdcflc.sweep.executors import make_executor
from tdcflc.sweep.spec import SweepSpec, load_spec
from tdcflc.sweep.store import ResultStore

FAILED = ("error",)
"""Statuses counted as failed on the bar (the run raised); "fell" and "diverged" are results."""


@dataclass(frozen=True)
class SweepOutcome:
    """What one ``run_sweep`` did."""

    out: Path
    n_runs: int
    """Distinct runs in the spec."""
    n_skipped: int
    """Of those, already in the store before this call."""
    n_ran: int
    """Rows this call wrote."""
    by_status: dict[str, int] = field(default_factory=dict)
    """Status counts of the rows this call wrote."""
    wall_s: float = 0.0
    executor: str = ""
    dashboard: str | None = None

    @property
    def complete(self) -> bool:
        return self.n_skipped + self.n_ran == self.n_runs


def _say(progress: bool, msg: str) -> None:
    if progress:
        print(f"[sweep] {msg}", file=sys.stderr, flush=True)


class SweepSession:
    """One store, opened as its one writer, and one executor, started at the first run and
    kept, for several specs in turn: ``tdcflc tune``'s PSO batches (each a spec of points) reuse
    the cluster or pool, and each worker prepares a preset once. :func:`run_sweep` is one
    session of one spec.

    Rows are written every ``batch_rows`` rows or ``batch_seconds`` seconds, across specs, and
    whatever is pending when the session ends, for any reason short of the process being killed.
    """

    def __init__(
        self,
        out: str | Path,
        *,
        executor: str = "dask",
        scheduler: str | None = None,
        client=None,
        workers: int | None = None,
        connect_timeout_s: float = 10.0,
        batch_rows: int = 1000,
        batch_seconds: float = 10.0,
        progress: bool = True,
        announce: bool | None = None,
    ) -> None:
        """``progress``: the messages and bar of each spec; ``announce``: the executor's and
        the dashboard's address when the executor starts (default: ``progress``)."""
        if isinstance(batch_rows, bool) or not isinstance(batch_rows, int) or batch_rows < 1:
            raise ParameterError(f"batch_rows must be an integer >= 1, got {batch_rows!r}")
        if not batch_seconds >= 0:
            raise ParameterError(f"batch_seconds must be >= 0, got {batch_seconds!r}")
        self.out = Path(out)
        self.executor_name = executor
        self.executor = make_executor(
            executor,
            scheduler=scheduler,
            client=client,
            workers=workers,
            connect_timeout_s=connect_timeout_s,
        )
        self.batch_rows, self.batch_seconds = batch_rows, float(batch_seconds)
        self.progress = progress
        self.announce = progress if announce is None else announce
        self.store: ResultStore | None = None
        self._started = False
        self._pending: list[dict] = []
        self._last_flush = time.monotonic()

    def __enter__(self) -> SweepSession:
        self.store = ResultStore(self.out, write=True)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            self.flush()
        finally:
            try:
                if self._started:
                    self._started = False
                    self.executor.__exit__(exc_type, exc, tb)
            finally:
                self.store.close()

    @property
    def dashboard(self) -> str | None:
        return self.executor.dashboard_link if self._started else None

    def flush(self) -> None:
        """Write the pending rows as one batch."""
        if self._pending:
            self.store.write(self._pending)
            self._pending.clear()
        self._last_flush = time.monotonic()

    def _start(self) -> None:
        self.executor.__enter__()
        self._started = True
        _say(self.announce, f"executor: {self.executor.describe()}")
        link = self.executor.dashboard_link
        if link:
            _say(self.announce, f"dashboard: {link}{_bokeh_note()}")

    def run(
        self,
        spec: SweepSpec | str | Path,
        *,
        on_row: Callable[[dict], None] | None = None,
        bar: bool | None = None,
        runs: list | None = None,
    ) -> SweepOutcome:
        """Run the runs of ``spec`` the store does not hold. ``on_row(row)`` is called for each
        row as it arrives (before it is written); ``bar``: a progress bar over this spec's runs
        (default: the session's ``progress``); ``runs``: ``spec.expand()`` when the caller has
        it already."""
        t0 = time.perf_counter()
        if not isinstance(spec, SweepSpec):
            spec = load_spec(spec)
        runs = spec.expand() if runs is None else runs
        store = self.store
        store.save_spec(spec.digest, spec.source or _as_toml_comment(spec))
        # the rows written and those this session holds for its next batch: a run an earlier
        # spec of the session ran is not run again before that batch is written
        stored = store.keys() | {r["key"] for r in self._pending}
        todo = [r for r in runs if r.key not in stored]
        n_skipped = len(runs) - len(todo)
        _say(
            self.progress,
            f"{spec.name}: {len(runs)} runs, {n_skipped} already stored, "
            f"{len(todo)} to run -> {self.out}",
        )
        counts: Counter = Counter()
        if not todo:
            return SweepOutcome(
                self.out, len(runs), n_skipped, 0, {}, time.perf_counter() - t0,
                self.executor_name, self.dashboard,
            )  # fmt: skip
        if not self._started:
            self._start()
        show = self.progress if bar is None else bar
        pbar = progress_bar(total=len(todo), desc="sweep", unit="run", disable=not show)
        try:
            for row in self.executor.imap_unordered(todo):
                if row.get("status") == "refused":
                    raise ClusterError(
                        f"worker {row.get('worker')} runs tdcflc {row.get('version')} "
                        f"(code {row.get('code')}), not the client's; refused: install the "
                        "same version on every worker (the rows stored so far are kept)"
                    )
                row["spec"] = spec.digest
                if on_row is not None:
                    on_row(row)
                self._pending.append(row)
                counts[row["status"]] += 1
                pbar.set_postfix(failed=sum(counts[s] for s in FAILED))
                pbar.update()
                if len(self._pending) >= self.batch_rows or (
                    time.monotonic() - self._last_flush >= self.batch_seconds
                ):
                    self.flush()
        except BaseException:
            self.flush()  # the runs done so far are kept, whatever stopped the sweep
            raise
        finally:
            pbar.close()
        return SweepOutcome(
            self.out, len(runs), n_skipped, sum(counts.values()), dict(counts),
            time.perf_counter() - t0, self.executor_name, self.dashboard,
        )  # fmt: skip


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    *,
    executor: str = "dask",
    scheduler: str | None = None,
    client=None,
    workers: int | None = None,
    connect_timeout_s: float = 10.0,
    batch_rows: int = 1000,
    batch_seconds: float = 10.0,
    progress: bool = True,
    dry_run: bool = False,
) -> SweepOutcome:
    """Run ``spec`` (a SweepSpec or a TOML path) into the store folder ``out``.

    ``executor``: "dask" (default; ``scheduler`` an address or ``client`` a Client, else a
    LocalCluster of ``workers`` processes), "processes" or "serial". ``dry_run``: plan only
    (count the runs and how many are stored), start nothing.
    """
    t0 = time.perf_counter()
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec)
    session = SweepSession(
        out,
        executor=executor,
        scheduler=scheduler,
        client=client,
        workers=workers,
        connect_timeout_s=connect_timeout_s,
        batch_rows=batch_rows,
        batch_seconds=batch_seconds,
        progress=progress,
    )  # validates everything before the store is touched
    out = Path(out)
    runs = spec.expand()  # every run validated before the store is touched
    if dry_run:
        stored = ResultStore(out).keys() if (out / "store.json").exists() else set()
        todo = [r for r in runs if r.key not in stored]
        _say(
            progress,
            f"{spec.name}: {len(runs)} runs, {len(runs) - len(todo)} stored, "
            f"{len(todo)} to run (dry run: nothing started)",
        )
        return SweepOutcome(out, len(runs), len(runs) - len(todo), 0, {}, 0.0, executor, None)
    with session:
        o = session.run(spec, runs=runs)
    wall = time.perf_counter() - t0
    if o.n_ran:
        shown = ", ".join(f"{n} {s}" for s, n in sorted(o.by_status.items()))
        _say(progress, f"done in {wall:.1f} s: {shown}; {len(session.store)} rows in the store")
    return dataclasses.replace(o, wall_s=wall)


def _bokeh_note() -> str:
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return " (it shows plots once bokeh>=3.1 is installed)"
    return ""


def _as_toml_comment(spec: SweepSpec) -> str:
    import json

    return "# built in code; its validated form:\n# " + json.dumps(spec.to_json()) + "\n"
