"""``tdcflc model ...``: export, render and describe the humanoid model."""

from __future__ import annotations

import argparse
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

from tdcflc.errors import ParameterError

CAMERAS = ("side", "front", "track")
KEYFRAMES = ("embrace", "straight")


def register(subparsers) -> None:
    p = subparsers.add_parser("model", help="the humanoid model: export, render, info")
    sub = p.add_subparsers(dest="model_command", metavar="ACTION")
    p.set_defaults(func=lambda _a: (p.print_help(), 2)[1])

    e = sub.add_parser("export", help="write the MJCF file (opens in python -m mujoco.viewer)")
    e.add_argument("path", type=Path, help="output .xml file")
    e.add_argument("--force", action="store_true", help="overwrite an existing file")
    e.add_argument("--fixed-base", action="store_true", help="torso welded to the world")
    e.add_argument("--no-torque-limit", action="store_true", help="unlimited motor torque")
    e.add_argument("--armature", type=float, default=None, help="armature of every joint [kg m^2]")
    e.set_defaults(func=_export)

    r = sub.add_parser("render", help="render the embrace keyframe headless to a PNG")
    r.add_argument("--out", type=Path, required=True, help="output .png")
    r.add_argument("--camera", choices=CAMERAS, default="track", help="default track")
    r.add_argument("--keyframe", choices=KEYFRAMES, default="embrace", help="default embrace")
    r.add_argument("--width", type=int, default=640)
    r.add_argument("--height", type=int, default=480)
    r.add_argument("--force", action="store_true", help="overwrite an existing file")
    r.set_defaults(func=_render)

    i = sub.add_parser("info", help="mass, height and the joint table")
    i.set_defaults(func=_info)

    b = sub.add_parser("mbar", help="admissible M-bar = alpha diag(M) at stance states (markdown)")
    b.add_argument(
        "--armature",
        type=float,
        nargs="+",
        default=[0.005, 0.02, 0.045],
        help="armatures to compare [kg m^2] (default 0.005 0.02 0.045)",
    )
    b.set_defaults(func=_mbar)


def _params(args: argparse.Namespace):
    from tdcflc.robot.params import RobotParams

    kw = {}
    if getattr(args, "no_torque_limit", False):
        kw["torque_limit_nm"] = None
    if getattr(args, "armature", None) is not None:
        kw["armature_kgm2"] = args.armature
    return RobotParams(**kw)


def _check_out(path: Path, force: bool, suffixes: tuple[str, ...]) -> None:
    if path.suffix.lower() not in suffixes:
        raise ParameterError(f"output {path} must end in {' or '.join(suffixes)}")
    if path.exists() and not force:
        raise ParameterError(f"{path} exists; pass --force to overwrite it")
    if not path.parent.is_dir():
        raise ParameterError(f"directory {path.parent} does not exist")


def _write_atomically(path: Path, write: Callable[[Path], None]) -> None:
    """``write(tmp)`` to a temporary file beside ``path``, then rename it: never half a file."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o644)  # mkstemp makes 0600 files
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _export(args: argparse.Namespace) -> int:
    from tdcflc.robot.model import build_mjcf, build_model

    _check_out(args.path, args.force, (".xml",))
    params = _params(args)
    text = build_mjcf(params, fixed_base=args.fixed_base)
    build_model(params, fixed_base=args.fixed_base)  # compiles: never write a broken file
    _write_atomically(args.path, lambda tmp: tmp.write_text(text))
    print(
        f"wrote {args.path} ({len(text)} bytes); "
        f"view it with: python -m mujoco.viewer --mjcf {args.path}"
    )
    return 0


def _render(args: argparse.Namespace) -> int:
    from tdcflc.robot.model import build_model, key_qpos
    from tdcflc.robot.render import render_pose

    _check_out(args.out, args.force, (".png",))
    m = build_model()
    img = render_pose(
        m, key_qpos(m, args.keyframe), camera=args.camera, width=args.width, height=args.height
    )
    import imageio.v3 as iio

    _write_atomically(args.out, lambda tmp: iio.imwrite(tmp, img, extension=".png"))
    print(f"wrote {args.out} ({img.shape[1]}x{img.shape[0]}, camera {args.camera})")
    return 0


def _info(args: argparse.Namespace) -> int:
    from tdcflc.robot.model import describe

    print(describe())
    return 0


def _mbar(args: argparse.Namespace) -> int:
    from tdcflc.robot.stance import mbar_markdown, mbar_report

    print(mbar_markdown(mbar_report(tuple(args.armature))))
    return 0
