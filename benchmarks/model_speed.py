"""Steps per second of the humanoid standing on both feet (dt = 1 ms), bare and with a numpy PD.

Run: ``python benchmarks/model_speed.py [--steps 5000] [--repeats 7]``. Writes the
``model_speed`` section of benchmarks/RESULTS.md. Medians over repeats; the ratio is measured in
the same run (interleaved), so machine load affects both sides alike.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import mujoco

sys.path.insert(0, str(Path(__file__).parent))
from _results import write_section
from tdcflc.robot import RobotParams, build_model, joint_dof_indices, joint_qpos_indices

KP, KD = 20.0, 0.5


def settled(model):
    """Data standing on both feet after 0.5 s under the PD (8 contacts)."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("embrace").id)
    qi, di = joint_qpos_indices(model), joint_dof_indices(model)
    q0 = d.qpos[qi].copy()
    for _ in range(500):
        d.ctrl[:] = KP * (q0 - d.qpos[qi]) - KD * d.qvel[di]
        mujoco.mj_step(model, d)
    return d, q0


def run_bare_python(model, d, n):
    t = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(model, d)
    return n / (time.perf_counter() - t)


def run_bare_c(model, d, n):
    t = time.perf_counter()
    mujoco.mj_step(model, d, nstep=n)
    return n / (time.perf_counter() - t)


def run_pd(model, d, q0, n):
    qi, di = joint_qpos_indices(model), joint_dof_indices(model)
    qpos, qvel, ctrl = d.qpos, d.qvel, d.ctrl
    t = time.perf_counter()
    for _ in range(n):
        ctrl[:] = KP * (q0 - qpos[qi]) - KD * qvel[di]
        mujoco.mj_step(model, d)
    return n / (time.perf_counter() - t)


def measure(params: RobotParams, steps: int, repeats: int) -> dict[str, float]:
    model = build_model(params)
    res: dict[str, list[float]] = {"bare (Python loop)": [], "bare (C loop)": [], "numpy PD": []}
    ncon = []
    still_standing = []
    for _ in range(repeats):
        d, q0 = settled(model)
        s = mujoco.MjData(model)
        mujoco.mj_copyData(s, model, d)
        ncon.append(d.ncon)
        # each loop restarts from the same settled state; the PD keeps it standing
        res["numpy PD"].append(run_pd(model, d, q0, steps))
        # bare loops: ctrl frozen at the settled holding torque, so the robot stays standing
        mujoco.mj_copyData(d, model, s)
        res["bare (Python loop)"].append(run_bare_python(model, d, steps))
        still_standing.append(d.qpos[2] > 0.95 * s.qpos[2] and d.ncon >= 8)
        mujoco.mj_copyData(d, model, s)
        res["bare (C loop)"].append(run_bare_c(model, d, steps))
        still_standing.append(d.qpos[2] > 0.95 * s.qpos[2] and d.ncon >= 8)
    out = {k: statistics.median(v) for k, v in res.items()}
    ratios = [p / b for p, b in zip(res["numpy PD"], res["bare (Python loop)"], strict=True)]
    out["ratio PD / bare (Python)"] = statistics.median(ratios)
    out["ncon"] = float(statistics.median(ncon))
    out["bare runs still standing"] = float(all(still_standing))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    variants = {
        "default (frictionloss 0.025 N m)": RobotParams(),
        "frictionloss off": RobotParams(frictionloss_nm=0.0),
    }
    rows = []
    for name, p in variants.items():
        r = measure(p, args.steps, args.repeats)
        rows.append((name, r))
        print(name, {k: round(v, 3) for k, v in r.items()})
    body = [
        f"`python benchmarks/model_speed.py --steps {args.steps} --repeats {args.repeats}`: "
        "floating-base model standing on both feet in the embrace posture (settled 0.5 s, "
        "8 contacts), dt = 1 ms, implicitfast, pyramidal cone. Median steps/s over "
        f"{args.repeats} repeats of {args.steps} steps; real-time factor = steps/s / 1000.",
        "",
        "| model | bare mj_step, Python loop | bare, C loop (nstep) | numpy PD + mj_step "
        "| ratio PD / bare | bare runs stayed up |",
        "|---|---|---|---|---|---|",
    ]
    for name, r in rows:
        body.append(
            f"| {name} | {r['bare (Python loop)']:,.0f} | {r['bare (C loop)']:,.0f} | "
            f"{r['numpy PD']:,.0f} | {r['ratio PD / bare (Python)']:.3f} | "
            f"{'yes' if r['bare runs still standing'] else 'no (drifts without the PD)'} |"
        )
    body.append("")
    body.append(
        "Bare = ctrl frozen at the settled holding torque (no controller). The numpy PD (24 "
        "joints: gather qpos/qvel, two multiply-adds, write ctrl) costs the difference between "
        "the bare Python loop and the PD column; the physics dominates. The machine is shared "
        "(2 cores, several processes), so single numbers move by 10-20 % between runs; compare "
        "the ratio."
    )
    if not args.no_write:
        path = write_section("model_speed", "Humanoid model: mj_step speed", "\n".join(body))
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
