"""``tdcflc fis ...``: describe, evaluate, plot, export, convert fuzzy systems, and export C.

A system is named by ``paper`` (the paper's printed rule base), ``sign-consistent`` (PM mirrored
from NM) or a file: ``.fis`` (MATLAB, Mamdani or Sugeno), ``.fcl`` (IEC 61131-7) or ``.fml``
(IEEE 1855). Every command checks its output paths before any work and refuses to replace a
file without ``--overwrite``. The logic lives in :mod:`tdcflc.fuzzy.systems` and the library.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

SPEC_HELP = "paper, sign-consistent, or a .fis / .fcl / .fml file"
BLOCK_HELP = "the FCL function block to read (default: the first)"
#: argparse reads "-1e-3" as an option; the eval command's values may be any float.
_NEGATIVE_NUMBER = re.compile(r"^-(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?$|^-(?:inf|nan)$", re.I)


def _plot(args: argparse.Namespace) -> int:
    from tdcflc.fuzzy.systems import load_system
    from tdcflc.report.fis_plots import check_figure_dir, figure_names, write_fis_figures

    if args.fis in ("paper", "sign-consistent"):  # cheap: check the folder before loading
        from tdcflc.fuzzy.paper import paper_fis

        check_figure_dir(
            args.out,
            figure_names(paper_fis(args.fis)),
            overwrite=args.overwrite,
            flag="--overwrite",
        )
    fis = load_system(args.fis, block=args.block).fis
    for path in write_fis_figures(fis, args.out, overwrite=args.overwrite, flag="--overwrite"):
        print(path)
    return 0


def _eval(args: argparse.Namespace) -> int:
    import numpy as np

    from tdcflc.errors import ParameterError
    from tdcflc.fuzzy.systems import load_system

    fis = load_system(args.fis, sampling="matlab" if args.matlab else "exact", block=args.block).fis
    if len(args.values) != fis.n_inputs:
        names = ", ".join(v.name for v in fis.inputs)
        raise ParameterError(
            f"{args.fis} has {fis.n_inputs} inputs ({names}); got {len(args.values)} values"
        )
    y = np.atleast_1d(fis.evaluate(np.array(args.values, dtype=float)))
    for var, v in zip(fis.outputs, y, strict=True):
        print(f"{var.name} = {float(v):.15g}")
    return 0


def _explain(args: argparse.Namespace) -> int:
    from tdcflc.errors import ParameterError
    from tdcflc.fuzzy.systems import load_system
    from tdcflc.fuzzy.textfile import check_output_path

    if args.figure is not None:
        check_output_path(args.figure, overwrite=args.overwrite, flag="--overwrite")
    fis = load_system(args.fis, block=args.block).fis
    if len(args.values) != fis.n_inputs:
        names = ", ".join(v.name for v in fis.inputs)
        raise ParameterError(
            f"{args.fis} has {fis.n_inputs} inputs ({names}); got {len(args.values)} values"
        )
    ex = fis.explain(args.values)
    print(ex.table())
    if args.figure is not None:
        print(ex.figure(args.figure, overwrite=args.overwrite, flag="--overwrite"))
    return 0


def _export(args: argparse.Namespace) -> int:
    from tdcflc.fuzzy.systems import load_system, save_system
    from tdcflc.fuzzy.textfile import check_output_path

    check_output_path(args.out, overwrite=args.overwrite, flag="--overwrite")
    fis = load_system(args.fis, block=args.block).fis
    print(save_system(fis, args.out, overwrite=args.overwrite, flag="--overwrite"))
    return 0


def _convert(args: argparse.Namespace) -> int:
    from tdcflc.fuzzy.systems import file_format, load_system, save_system
    from tdcflc.fuzzy.textfile import check_output_path

    check_output_path(args.dst, overwrite=args.overwrite, flag="--overwrite")
    file_format(Path(args.dst), "output")
    loaded = load_system(args.src, block=args.block)
    for note in loaded.notes:
        print(f"note: {note}")
    print(save_system(loaded.fis, args.dst, overwrite=args.overwrite, flag="--overwrite"))
    return 0


def _export_c(args: argparse.Namespace) -> int:
    from tdcflc.fuzzy.c_export import c_source
    from tdcflc.fuzzy.systems import load_system
    from tdcflc.fuzzy.textfile import check_output_path, write_text_atomic

    check_output_path(args.out, overwrite=args.overwrite, flag="--overwrite")
    text = c_source(load_system(args.fis, block=args.block).fis, prefix=args.prefix, tdc=args.tdc)
    print(write_text_atomic(args.out, text, overwrite=args.overwrite, flag="--overwrite"))
    return 0


def _info(args: argparse.Namespace) -> int:
    from tdcflc.fuzzy.systems import describe, load_system

    for line in describe(load_system(args.fis, block=args.block)):
        print(line)
    return 0


def register(subparsers) -> None:
    """Add the ``fis`` command group."""
    p = subparsers.add_parser(
        "fis", help="fuzzy systems: info, eval, explain, plot, export, convert, export-c"
    )
    sub = p.add_subparsers(dest="fis_command", metavar="ACTION")
    p.set_defaults(func=lambda _args: (p.print_help(), 2)[1])
    overwrite = {"action": "store_true", "help": "replace existing output files"}

    q = sub.add_parser("plot", help="write membership-function and control-surface PNGs")
    q.add_argument("fis", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.add_argument("--out", type=Path, default=Path("figures"), help="output directory")
    q.add_argument("--overwrite", **overwrite)
    q.set_defaults(func=_plot)

    q = sub.add_parser("eval", help="evaluate at one point: tdcflc fis eval F.fis 0.3 -1e-3")
    q._negative_number_matcher = _NEGATIVE_NUMBER  # "-1e-3" is a value, not an option
    q.add_argument("fis", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.add_argument("values", nargs="+", type=float, help="one value per input, in order")
    q.add_argument("--matlab", action="store_true", help="MATLAB's 101-sample defuzzification")
    q.set_defaults(func=_eval)

    q = sub.add_parser(
        "explain",
        help="every rule's strength, the implied and aggregated sets and the output at one point",
    )
    q._negative_number_matcher = _NEGATIVE_NUMBER  # "-1e-3" is a value, not an option
    q.add_argument("fis", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.add_argument("values", nargs="+", type=float, help="one value per input, in order")
    q.add_argument("--figure", type=Path, default=None, help="also draw the sets (PNG)")
    q.add_argument("--overwrite", **overwrite)
    q.set_defaults(func=_explain)

    q = sub.add_parser("export", help="write the system as a .fis, .fcl or .fml file")
    q.add_argument("fis", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.add_argument("out", type=Path, help="the file to write (.fis, .fcl or .fml)")
    q.add_argument("--overwrite", **overwrite)
    q.set_defaults(func=_export)

    q = sub.add_parser(
        "convert", help="convert between .fis, .fcl and .fml: tdcflc fis convert A.fis B.fml"
    )
    q.add_argument("src", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.add_argument("dst", type=Path, help="the file to write (.fis, .fcl or .fml)")
    q.add_argument("--overwrite", **overwrite)
    q.set_defaults(func=_convert)

    q = sub.add_parser(
        "export-c", help="write a dependency-free C99 header: tdcflc fis export-c F.fis --out flc.h"
    )
    q.add_argument("fis", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.add_argument("--out", type=Path, required=True, help="the header to write")
    q.add_argument("--prefix", default="flc", help="C name prefix (default flc)")
    q.add_argument(
        "--tdc", action="store_true", help="also the TDC-FLC law (2-input, 1-output systems)"
    )
    q.add_argument("--overwrite", **overwrite)
    q.set_defaults(func=_export_c)

    q = sub.add_parser("info", help="type, variables, sets, rules and what the reader tolerated")
    q.add_argument("fis", help=SPEC_HELP)
    q.add_argument("--block", default=None, help=BLOCK_HELP)
    q.set_defaults(func=_info)
