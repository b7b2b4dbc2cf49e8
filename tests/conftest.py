"""Shared test set-up: headless rendering backend, deterministic seeds, the suite on every core
(pytest-xdist, when it is installed), and a guard that the suite writes nothing into the
checkout."""

import atexit
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]

BUILD_CACHES = (
    "__pycache__",
    ".pytest_cache",
    ".ruff_cache",
    ".import_linter_cache",
    ".egg-info",
    ".nbi",
    ".nbc",
)
"""Path parts that are build caches (Python's and numba's bytecode, the tools' caches, the
package metadata pip writes): the only things a test run may add to the checkout."""

MAX_DEFAULT_WORKERS = 4
"""The most xdist workers a plain ``pytest`` starts (one per usable core up to this): each
worker is a whole pytest process (a serial run here peaked at 0.85 GB) that compiles, on a cold
numba cache, the kernels its own test files use. Tried on 2 cores only (docs/architecture.md,
"The test suite"); ``-n N`` chooses another count."""

try:  # hypothesis keeps its example database in the working directory unless told otherwise
    from hypothesis import settings

    settings.register_profile("tdcflc", database=None)
    settings.load_profile("tdcflc")
except ImportError:  # pragma: no cover - hypothesis is in the test extra
    pass

if "HYPOTHESIS_STORAGE_DIRECTORY" not in os.environ:
    # and its other caches too (the constants it reads from the local modules, written in the
    # first test that draws one: ``.hypothesis/constants`` in the working directory), so they
    # go into a folder of this run, which xdist's workers inherit and the process that made
    # it removes at exit
    _HYPOTHESIS_DIR = tempfile.mkdtemp(prefix="tdcflc-hypothesis-")
    os.environ["HYPOTHESIS_STORAGE_DIRECTORY"] = _HYPOTHESIS_DIR
    atexit.register(shutil.rmtree, _HYPOTHESIS_DIR, ignore_errors=True)


def _is_xdist_worker(config: pytest.Config) -> bool:
    return hasattr(config, "workerinput")


def _usable_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _parallel_by_default(config: pytest.Config) -> None:
    """A plain ``pytest`` (no paths named, no ``-n``) runs on every usable core (at most
    :data:`MAX_DEFAULT_WORKERS`), a test file per worker at a time (``--dist loadfile``: a
    module's fixtures are built once), the files in collection order
    (``--no-loadscope-reorder``: xdist's default sends the files with the most tests first,
    which would leave the 105 s hardware-study file, two tests, to the end). Named paths,
    ``-n N`` (``-n 0``: one process), ``-p no:xdist``, ``--pdb`` and ``--collect-only`` keep
    pytest's own behaviour."""
    if not config.pluginmanager.hasplugin("xdist"):
        return
    opt = config.option
    if opt.numprocesses is not None or opt.dist != "no" or opt.tx:
        return  # the user chose
    if opt.collectonly or opt.usepdb:
        return
    if config.args_source != pytest.Config.ArgsSource.TESTPATHS:
        return  # files or folders named: a selection, usually small
    workers = min(_usable_cores(), MAX_DEFAULT_WORKERS)
    if workers < 2:
        return
    # what xdist's own pytest_cmdline_main makes of "-n N --dist loadfile --no-loadscope-reorder"
    # (its pytest_configure, trylast, then starts the distributed session from these)
    opt.numprocesses = workers
    opt.dist = "loadfile"
    opt.loadscopereorder = False
    opt.tx = ["popen"] * workers


def pytest_configure(config: pytest.Config) -> None:
    if not _is_xdist_worker(config):
        _parallel_by_default(config)


def _checkout_state() -> set[str] | None:
    """Every changed, untracked and ignored path of the checkout (build caches left out), or
    None when the tests do not run from a git checkout."""
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        return None
    out = subprocess.run(
        [git, "status", "--porcelain", "--ignored=matching", "--untracked-files=all"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    if out.returncode != 0:
        return None
    lines = out.stdout.splitlines()
    return {line for line in lines if not any(part in line for part in BUILD_CACHES)}


_BEFORE = pytest.StashKey[set[str] | None]()
_CHANGED = pytest.StashKey[list[str]]()


def pytest_sessionstart(session: pytest.Session) -> None:
    """The checkout's state before any test runs, taken once by the process that runs the
    session: pytest itself, or xdist's controller (before it starts its workers)."""
    if not _is_xdist_worker(session.config):
        session.config.stash[_BEFORE] = _checkout_state()


def pytest_sessionfinish(session: pytest.Session) -> None:
    """Fails the run if any test added, changed or removed a file of the checkout (a test
    writes into tmp_path, never beside the sources). Runs after the last test of every worker
    (xdist's controller has stopped them by then)."""
    config = session.config
    if _is_xdist_worker(config) or _BEFORE not in config.stash:
        return
    before, after = config.stash[_BEFORE], _checkout_state()
    if before is None or after is None:
        return
    changed = [
        *(f"new or changed: {a}" for a in sorted(after - before)),
        *(f"gone: {g}" for g in sorted(before - after)),
    ]
    if changed:
        config.stash[_CHANGED] = changed
        if session.exitstatus == pytest.ExitCode.OK:
            session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter, exitstatus, config: pytest.Config) -> None:
    changed = config.stash.get(_CHANGED, [])
    if changed:
        terminalreporter.section("the test run changed the checkout", sep="!", red=True)
        terminalreporter.write_line("tests must write into tmp_path, never beside the sources:")
        for line in changed:
            terminalreporter.write_line(f"  {line}")
