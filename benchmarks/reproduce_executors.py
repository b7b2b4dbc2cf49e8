"""Wall time of the default ``tdcflc reproduce`` with each executor of its Monte Carlo.

``tdcflc reproduce`` (20 seeds, 2 workers, figures, filmstrip and video: the default command)
is run whole, in a subprocess, once per variant and repeat, the variants interleaved so that a
shared machine's load falls on all alike:

- ``processes``: ``--executor processes`` (a local process pool of the sweep engine);
- ``dask``: ``--executor dask`` (a ``LocalCluster`` of 2 single-threaded worker processes);
- ``peer`` (with ``--peer-src DIR``): the same command run from another source tree (e.g. the
  main branch's ``src``, before the Monte Carlo moved onto the sweep engine), the peer the
  ratios are against.

For each run: the command's wall time, the Monte Carlo's (from results.json's messages), and
the CPU time other processes took from the machine meanwhile (``/proc/stat`` busy time minus
this run's own, from ``getrusage`` of the children), which says how quiet the machine was.

    python benchmarks/reproduce_executors.py [--repeats 1] [--peer-src /path/to/main/src]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _results import write_section

SRC = Path(__file__).resolve().parents[1] / "src"
_MC = re.compile(r"^Monte Carlo: (\d+) runs in (\d+(?:\.\d+)?) s")


def _busy_s() -> float:
    """CPU time [s] the whole machine has been busy (all cores, from /proc/stat)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (sum(v[:8]) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def _children_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(src: Path, extra: list[str], keep: Path | None) -> dict:
    """One default ``tdcflc reproduce`` from the sources ``src``; its times (its results.json
    copied to ``keep`` when given)."""
    env = {**os.environ, "PYTHONPATH": str(src), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        busy0, ours0, t0 = _busy_s(), _children_s(), time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-m", "tdcflc", "reproduce", "--out", str(out), "--no-progress",
             *extra],
            check=False, capture_output=True, text=True, env=env,
        )  # fmt: skip
        wall = time.perf_counter() - t0
        ours = _children_s() - ours0
        others = max(0.0, _busy_s() - busy0 - ours)
        if not (out / "results.json").is_file():
            raise RuntimeError(f"reproduce failed ({done.returncode}): {done.stderr[-2000:]}")
        res = json.loads((out / "results.json").read_text())
        if keep is not None:
            keep.parent.mkdir(parents=True, exist_ok=True)
            keep.write_text((out / "results.json").read_text())
    mc = next((m for m in map(_MC.match, res["messages"]) if m), None)
    return {
        "wall_s": wall,
        "mc_s": float(mc.group(2)) if mc else float("nan"),
        "runs": int(mc.group(1)) if mc else 0,
        "cpu_s": ours,
        "others_cores": others / wall,
        "failed": res["failed_stages"],
        "exit": done.returncode,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--src", type=Path, default=SRC, help="the sources measured (this tree's)")
    ap.add_argument("--peer-src", type=Path, help="sources of the peer (e.g. main's src)")
    ap.add_argument("--keep", type=Path, help="copy each run's results.json into this folder")
    args = ap.parse_args(argv)
    variants = {
        "processes": (args.src, ["--executor", "processes"]),
        "dask": (args.src, ["--executor", "dask"]),
    }
    if args.peer_src is not None:
        variants = {"peer": (args.peer_src, []), **variants}
    got: dict[str, list[dict]] = {v: [] for v in variants}
    for i in range(args.repeats):
        for name, (src, extra) in variants.items():
            keep = None if args.keep is None else args.keep / f"{name}-{i + 1}.json"
            r = _run(src, extra, keep)
            got[name].append(r)
            print(
                f"[{i + 1}/{args.repeats}] {name}: {r['wall_s']:.1f} s wall, Monte Carlo "
                f"{r['mc_s']:.1f} s ({r['runs']} runs), CPU {r['cpu_s']:.0f} s, other load "
                f"{r['others_cores']:.2f} cores, exit {r['exit']}, failed stages {r['failed']}",
                flush=True,
            )
    med = {v: {k: statistics.median(r[k] for r in rs) for k in ("wall_s", "mc_s", "cpu_s",
                                                                   "others_cores")}
           for v, rs in got.items()}  # fmt: skip
    peer = "peer" if "peer" in med else "processes"
    lines = [
        f"Default `tdcflc reproduce` (20 seeds, 2 workers, figures, filmstrip, video), whole "
        f"command in a subprocess, {args.repeats} repeat(s) interleaved; medians. `other load`: "
        "CPU other processes took meanwhile, in cores of the machine's 2.",
        "",
        f"| variant | wall [s] | Monte Carlo [s] | CPU [s] | other load [cores] | wall / {peer} |",
        "|---|---|---|---|---|---|",
    ]
    for v, m in med.items():
        lines.append(
            f"| {v} | {m['wall_s']:.1f} | {m['mc_s']:.1f} | {m['cpu_s']:.0f} | "
            f"{m['others_cores']:.2f} | {m['wall_s'] / med[peer]['wall_s']:.3f} |"
        )
    if args.peer_src is not None:
        lines += ["", f"peer: the sources in `{args.peer_src}`."]
    write_section(
        "reproduce_executors", "`tdcflc reproduce`'s Monte Carlo: executors", "\n".join(lines)
    )
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
