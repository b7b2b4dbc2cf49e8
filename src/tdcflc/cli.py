"""The ``tdcflc`` command: thin; it parses, calls library functions and prints.

Each sub-package that has commands provides ``tdcflc.<pkg>.cli.register(subparsers)``;
this module only collects them, so a part that is not built yet simply has no command.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from tdcflc import __version__
from tdcflc.errors import TdcflcError

# (module, what it provides) in the order shown by --help.
COMMAND_MODULES: tuple[tuple[str, str], ...] = (
    ("tdcflc.sim.cli", "reproduce, run: the paper's experiments"),
    ("tdcflc.fuzzy.cli", "fis: fuzzy inference systems"),
    ("tdcflc.robot.cli", "model: the humanoid model"),
    ("tdcflc.gait.cli", "gait: walking trajectories"),
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tdcflc",
        description="Time-delay control with a fuzzy logic compensator for humanoid robots.",
    )
    parser.add_argument("--version", action="version", version=f"tdcflc {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name, _ in COMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:  # a real missing dependency, not a missing part
                raise
            continue
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except TdcflcError as exc:
        print(f"tdcflc: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # `tdcflc ... | head`: the reader left; not an error of ours
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # no second traceback when Python flushes stdout
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
