"""Commands ``tdcflc reproduce`` (the main job) and ``tdcflc run`` (one simulation)."""

from __future__ import annotations

import json
import sys


def register(subparsers) -> None:
    from tdcflc.sim.experiments import CONTROLLERS, PRESET_NAMES

    p = subparsers.add_parser(
        "reproduce",
        help="run the paper's experiment and the whole-body walk; write results, figures, report",
        description="Run every experiment preset (Monte Carlo over seeds, every controller), "
        "then write results.json, the figures, the video and report.md into a NEW run folder.",
    )
    p.add_argument("--quick", action="store_true", help="fewer seeds (3), shorter walk")
    p.add_argument("--out", metavar="DIR", help="run folder (default runs/<UTC timestamp>)")
    p.add_argument("--overwrite", action="store_true", help="replace DIR if it exists")
    p.add_argument("--seeds", type=int, metavar="N", help="noise seeds per case (default 20)")
    p.add_argument("--jobs", type=int, default=2, metavar="J", help="worker processes (2)")
    p.add_argument("--no-render", action="store_true", help="skip the filmstrip and video")
    p.add_argument("--no-progress", action="store_true", help="no progress bars and messages")
    p.add_argument(
        "--experiment", action="append", choices=PRESET_NAMES, help="only this preset (repeatable)"
    )
    p.set_defaults(func=_reproduce)

    r = subparsers.add_parser(
        "run",
        help="simulate one preset / setting / controller / seed and print its metrics",
    )
    r.add_argument("preset", choices=PRESET_NAMES)
    r.add_argument("--controller", choices=CONTROLLERS, default="tdc-flc")
    r.add_argument("--setting", default="mbar-model", help="M-bar setting of the preset")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--quick", action="store_true", help="the quick (shorter) variant")
    r.add_argument("--save", metavar="FILE.npz", help="also save the full log")
    r.set_defaults(func=_run)


def _reproduce(args) -> int:
    from tdcflc.reproduce import ReproduceOptions, reproduce

    opts = ReproduceOptions(
        quick=args.quick,
        seeds=args.seeds,
        jobs=args.jobs,
        out=args.out,
        overwrite=args.overwrite,
        progress=not args.no_progress,
        render=not args.no_render,
        experiments=tuple(args.experiment) if args.experiment else ReproduceOptions().experiments,
        command=" ".join(["tdcflc", *sys.argv[1:]]) if sys.argv else "tdcflc reproduce",
    )
    path = reproduce(opts)
    print(path)
    return 0


def _run(args) -> int:
    import numpy as np

    from tdcflc.errors import ParameterError
    from tdcflc.sim import experiments as ex

    preset = ex.get_preset(args.preset)
    preset.setting(args.setting)
    if args.seed < 0:
        raise ParameterError(f"--seed must be >= 0, got {args.seed}")
    prepared = ex.prepare(args.preset, args.quick)
    res = ex.run_case(prepared, args.setting, args.controller, args.seed)
    out = {
        "preset": args.preset,
        "setting": args.setting,
        "controller": args.controller,
        "seed": args.seed,
        "status": res.status,
        "failure": res.failure.to_json() if res.failure else None,
        "simulated_s": res.n_done * res.dt_s,
        "real_time_factor": res.real_time_factor,
        "joints": res.metrics(preset.test_joints),
    }
    if args.save:
        np.savez_compressed(
            args.save,
            joint_names=np.array(res.joint_names),
            t_s=res.t_s,
            q=res.q,
            qd=res.qd,
            q_ref=res.q_ref,
            tau_cmd=res.tau_cmd,
            tau_applied=res.tau_applied,
            coulomb=res.coulomb,
            viscous=res.viscous,
            noise=res.noise,
            s=res.s,
            correction=res.correction,
            qpos=res.qpos,
            cop_xy=res.cop_xy,
            foot_force_n=res.foot_force_n,
        )
    print(json.dumps(out, indent=2))
    return 0 if res.complete else 3
