"""Rebuild ``report.md`` of a finished run from its ``results.json``.

    python -m tdcflc.report runs/<name> [--deviations docs/deviations.md]

Useful after editing the docs: the simulation is not run again. The figures listed in
``results.json`` are embedded; the report is replaced atomically.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from tdcflc.errors import ParameterError, TdcflcError
from tdcflc.report.markdown import load_results, write_report


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tdcflc.report", description="Rebuild report.md of a run folder."
    )
    parser.add_argument("run_dir", type=Path, help="run folder holding results.json")
    parser.add_argument(
        "--deviations",
        type=Path,
        default=None,
        help="Markdown file of deviations from the paper to include (e.g. docs/deviations.md)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="output path (default: <run_dir>/report.md)"
    )
    args = parser.parse_args(argv)
    try:
        if not args.run_dir.is_dir():
            raise ParameterError(f"run_dir {str(args.run_dir)!r} is not a folder")
        results = load_results(args.run_dir / "results.json")
        deviations = None
        if args.deviations is not None:
            if not args.deviations.is_file():
                raise ParameterError(f"--deviations {str(args.deviations)!r} is not a file")
            deviations = args.deviations.read_text()
        out = write_report(results, {}, args.out or args.run_dir / "report.md", deviations)
    except TdcflcError as exc:
        print(f"python -m tdcflc.report: error: {exc}", file=sys.stderr)
        return 1
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
