"""What the report stage of ``tdcflc reproduce`` costs: figures, report.md, filmstrip, video.

    MUJOCO_GL=egl python benchmarks/bench_report.py [--repeat 3]

Times are medians over ``--repeat`` runs, on data shaped like a real run (one 3 s step at
1 kHz; 480 x 360 video frames). Writes the ``report`` section of benchmarks/RESULTS.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np

from _results import median_time, write_section
from tdcflc.report import figures as F
from tdcflc.report import media


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--frames", type=int, default=60, help="video frames to encode/render")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 3.0, 0.001)
    n = t.size
    q_ref = 0.2 * np.sin(2 * np.pi * t)
    q = q_ref + 0.002 * rng.normal(size=n)
    tau = rng.normal(size=n)
    support = np.where(t < 1.0, "double", np.where(t < 2.0, "left", "double"))
    zmp = np.c_[0.02 * t, 0.02 * np.sin(t)]
    rows: list[tuple[str, float]] = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        cases = {
            "Fig. 6 disturbance": lambda: F.disturbance_figure(
                t, 3 * np.sign(q), 0.05 * q, tau, out=out / "f6.png"
            ),
            "Fig. 7 response": lambda: F.response_figure(t, q_ref, q, "tdc", out=out / "f7.png"),
            "Fig. 9 torque (2 controllers)": lambda: F.torque_figure(
                t, {"tdc": tau, "tdc-flc": 0.5 * tau}, out=out / "f9.png"
            ),
            "ZMP / CoP": lambda: F.zmp_cop_figure(
                t, zmp, zmp + 0.01 * rng.normal(size=(n, 2)), support, out=out / "z.png"
            ),
            "double-support torques (2 x 6 joints)": lambda: F.double_support_torques_figure(
                t,
                rng.normal(size=(n, 6)),
                rng.normal(size=(n, 6)),
                support,
                ["a", "b", "c", "d", "e", "f"],
                torque_limit_nm=2.5,
                out=out / "ds.png",
            ),
        }
        for name, fn in cases.items():
            rows.append((f"{name}, build + save 150 dpi PNG", median_time(fn, args.repeat)))
        frames = [rng.integers(0, 255, (360, 480, 3), dtype=np.uint8) for _ in range(args.frames)]
        smooth = [np.full((360, 480, 3), (4 * k) % 256, dtype=np.uint8) for k in range(args.frames)]
        mp4 = median_time(
            lambda: media.write_video(smooth, out / "v.mp4", progress=False), args.repeat
        )
        gif = median_time(
            lambda: media.write_video(smooth, out / "v.gif", progress=False), args.repeat
        )
        rows.append(("mp4 encode, per 480 x 360 frame", mp4 / args.frames))
        rows.append(("GIF encode (fallback), per 480 x 360 frame", gif / args.frames))
        rows.append(
            (
                "filmstrip of 6 frames 480 x 360, compose + PNG",
                median_time(
                    lambda: media.filmstrip(frames[:6], out / "fs.png", [str(i) for i in range(6)]),
                    args.repeat,
                ),
            )
        )
        render_note = ""
        try:
            from tdcflc.robot.model import build_model, key_qpos
            from tdcflc.robot.render import render_frames

            model = build_model()
            qs = np.tile(key_qpos(model, "embrace"), (args.frames, 1))

            def render():
                for _ in render_frames(model, qs, camera="track", width=480, height=360):
                    pass

            render()  # context creation, first frame
            rows.append(
                (
                    "MuJoCo render, per 480 x 360 frame (after start-up)",
                    median_time(render, args.repeat) / args.frames,
                )
            )
        except Exception as exc:  # rendering is optional here; say why it is missing
            render_note = f"\n\nRendering not measured: {type(exc).__name__}: {exc}"
    body = (
        f"Median of {args.repeat} runs; data shaped like a run (3 s at 1 kHz; {args.frames} video "
        f"frames, MUJOCO_GL={os.environ.get('MUJOCO_GL')}).\n\n| step | time |\n|---|---|\n"
        + "\n".join(f"| {name} | {sec * 1e3:.1f} ms |" for name, sec in rows)
        + render_note
        + "\n\nA 10 s walk at 30 fps is 300 frames: rendering dominates the video cost."
    )
    write_section("report", "Report stage: figures, report.md, filmstrip and video", body)
    print(body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
