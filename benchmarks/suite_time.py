"""The test suite's time as CI meets it: a fresh clone, a cold numba cache, wall and CPU time.

Clones the committed tree (``--ref``, default ``HEAD``) into a new temporary folder, so no
``__pycache__`` and none of numba's cache files exist yet, and runs ``python -m pytest`` there
with ``NUMBA_CACHE_DIR`` and ``TDCFLC_CACHE_DIR`` in new empty folders and ``PYTHONPATH`` on
the clone's ``src`` (the environment's installed dependencies, this tree's code). Prints the
wall time, the CPU time of pytest and every process it waited for (its xdist workers and their
subprocesses: ``resource.getrusage(RUSAGE_CHILDREN)``, user + system), the load average
before and after, and pytest's closing line. Nothing is written into this checkout: the
clone and the caches are removed afterwards (``--keep`` keeps them and says where).

CI's own run also installs the package (``pip install '.[test]'``); that time is not counted.
On a shared machine the wall time counts the other jobs' time slices too: compare CPU times,
or runs made in the same conditions one after the other.

    python benchmarks/suite_time.py                       # the whole suite (CI's command)
    python benchmarks/suite_time.py -m "not slow"         # the quick subset
    python benchmarks/suite_time.py --ref main -- -n 0    # main, in one process
    python benchmarks/suite_time.py --json /tmp/t.json -- --durations=40
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _closing_line(text: str) -> str:
    lines = [ln.strip("= ") for ln in text.splitlines() if re.search(r" in [\d.]+s", ln)]
    return lines[-1] if lines else "(no closing line)"


def run_suite(ref: str, marker: str | None, extra: list[str], keep: bool) -> dict:
    """Clone ``ref``, run the suite there on cold caches, and return the measurements."""
    work = Path(tempfile.mkdtemp(prefix="tdcflc-suite-"))
    clone, numba_cache, traj_cache = work / "clone", work / "numba-cache", work / "tdcflc-cache"
    numba_cache.mkdir()
    traj_cache.mkdir()
    try:
        sha = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--verify", f"{ref}^{{commit}}"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        subprocess.run(["git", "clone", "-q", "--no-checkout", str(ROOT), str(clone)], check=True)
        subprocess.run(["git", "-C", str(clone), "checkout", "-q", sha], check=True)
        commit = sha[:7]
        # the clone's src first; whatever else the caller's PYTHONPATH holds stays behind it
        path = [str(clone / "src"), *filter(None, os.environ.get("PYTHONPATH", "").split(":"))]
        env = dict(
            os.environ,
            PYTHONPATH=os.pathsep.join(path),
            NUMBA_CACHE_DIR=str(numba_cache),
            TDCFLC_CACHE_DIR=str(traj_cache),
            MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"),
        )
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
        if marker is not None:
            cmd += ["-m", marker]
        cmd += extra
        load_before = os.getloadavg()
        cpu0, t0 = _children_cpu_s(), time.perf_counter()
        p = subprocess.run(cmd, cwd=clone, env=env, capture_output=True, text=True)
        wall, cpu = time.perf_counter() - t0, _children_cpu_s() - cpu0
        load_after = os.getloadavg()
        out = {
            "ref": ref,
            "commit": commit,
            "command": " ".join(cmd[1:]),
            "returncode": p.returncode,
            "wall_s": round(wall, 1),
            "cpu_s": round(cpu, 1),
            "load_before": [round(x, 2) for x in load_before],
            "load_after": [round(x, 2) for x in load_after],
            "cores": os.cpu_count(),
            "closing_line": _closing_line(p.stdout),
            "stdout_tail": p.stdout[-6000:],
            "stderr_tail": p.stderr[-2000:],
        }
        if keep:
            out["kept"] = str(work)
        return out
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ref", default="HEAD", help="the commit to clone and test (default HEAD)")
    ap.add_argument("-m", dest="marker", default=None, help='a marker expression ("not slow")')
    ap.add_argument("--json", type=Path, help="also write the measurements to this file")
    ap.add_argument("--keep", action="store_true", help="keep the clone and the caches")
    ap.add_argument("pytest_args", nargs="*", help="after --: more pytest arguments")
    args = ap.parse_args(argv)
    if args.json is not None and ROOT in args.json.resolve().parents:
        ap.error(f"--json {args.json}: write outside the checkout {ROOT}")
    r = run_suite(args.ref, args.marker, args.pytest_args, args.keep)
    print(r["stdout_tail"][-3000:])
    print(
        f"suite at {r['commit']} ({r['command']}): wall {r['wall_s']:.1f} s, "
        f"CPU {r['cpu_s']:.1f} s (user + system of pytest and its children), "
        f"{r['cores']} cores, load average "
        f"{r['load_before'][0]:.2f} before, {r['load_after'][0]:.2f} after; "
        f"exit {r['returncode']}: {r['closing_line']}"
    )
    if args.json is not None:
        args.json.write_text(json.dumps(r, indent=1))
    return 0 if r["returncode"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
