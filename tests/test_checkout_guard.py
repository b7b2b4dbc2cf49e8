"""The suite's guard (tests/conftest.py): a run that writes into the checkout fails, in one
process and under pytest-xdist, and a plain ``pytest`` runs on the usable cores."""

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

CONFTEST = Path(__file__).with_name("conftest.py")
HAS_XDIST = importlib.util.find_spec("xdist") is not None

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="the guard reads git status")

WRITES = """
from pathlib import Path

def test_writes_beside_the_sources():
    (Path(__file__).resolve().parents[1] / "stray.txt").write_text("x")

def test_other():
    pass
"""

CLEAN = """
def test_clean(tmp_path):
    (tmp_path / "fine.txt").write_text("x")

def test_other():
    pass
"""


def _checkout(tmp_path: Path, test_text: str) -> Path:
    """A git checkout holding tests/conftest.py (the suite's own) and one test file."""
    root = tmp_path / "checkout"
    (root / "tests").mkdir(parents=True)
    shutil.copy(CONFTEST, root / "tests" / "conftest.py")
    (root / "tests" / "test_it.py").write_text(test_text)
    (root / "pytest.ini").write_text("[pytest]\ntestpaths = tests\n")
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run([*git, "init", "-q"], cwd=root, check=True)
    subprocess.run([*git, "add", "-A"], cwd=root, check=True)
    subprocess.run([*git, "commit", "-q", "-m", "t"], cwd=root, check=True)
    return root


def _pytest(root: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTEST_", "COV_"))}
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-q", *args],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,  # a hang guard only: a loaded machine takes minutes
    )


def test_a_run_that_writes_into_the_checkout_fails_in_one_process(tmp_path):
    root = _checkout(tmp_path, WRITES)
    p = _pytest(root, "-p", "no:xdist")
    assert p.returncode == pytest.ExitCode.TESTS_FAILED, p.stdout + p.stderr
    assert "2 passed" in p.stdout
    assert "the test run changed the checkout" in p.stdout
    assert "new or changed: ?? stray.txt" in p.stdout


def test_a_clean_run_of_a_named_file_passes_in_one_process(tmp_path):
    root = _checkout(tmp_path, CLEAN)
    p = _pytest(root, "-vv", "tests/test_it.py")  # -q -vv: pytest's -v
    assert p.returncode == pytest.ExitCode.OK, p.stdout + p.stderr
    assert "2 passed" in p.stdout
    assert "changed the checkout" not in p.stdout
    assert "[gw" not in p.stdout and "workers" not in p.stdout


needs_xdist = pytest.mark.skipif(not HAS_XDIST, reason="pytest-xdist is in the test extra")


@pytest.mark.slow
@needs_xdist
def test_a_run_that_writes_into_the_checkout_fails_under_xdist(tmp_path):
    root = _checkout(tmp_path, WRITES)
    p = _pytest(root, "-n", "2")
    assert p.returncode == pytest.ExitCode.TESTS_FAILED, p.stdout + p.stderr
    assert "2 passed" in p.stdout
    assert "the test run changed the checkout" in p.stdout
    assert "new or changed: ?? stray.txt" in p.stdout


@pytest.mark.slow
@needs_xdist
def test_a_plain_pytest_runs_on_the_usable_cores(tmp_path):
    root = _checkout(tmp_path, CLEAN)
    cores = min(len(os.sched_getaffinity(0)), 4)
    p = _pytest(root, "-vv")
    assert p.returncode == pytest.ExitCode.OK, p.stdout + p.stderr
    assert "2 passed" in p.stdout
    assert "changed the checkout" not in p.stdout
    if cores >= 2:
        assert f"created: {cores}/{cores} workers" in p.stdout, p.stdout
        assert "[gw0]" in p.stdout or "[gw1]" in p.stdout
    else:
        assert "[gw" not in p.stdout
