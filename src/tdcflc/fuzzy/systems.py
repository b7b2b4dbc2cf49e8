"""Naming, loading, saving and describing systems, by what the user types: a built-in name
(``paper``, ``sign-consistent``) or a file whose suffix says its format (``.fis`` MATLAB,
``.fcl`` IEC 61131-7, ``.fml`` IEEE 1855). The ``tdcflc fis`` commands are thin wrappers around
these."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from tdcflc.errors import ParameterError
from tdcflc.fuzzy.fcl_io import fcl_text, read_fcl
from tdcflc.fuzzy.fis_io import fis_text, read_fis
from tdcflc.fuzzy.fis_parse import FisFile
from tdcflc.fuzzy.fml_io import fml_text, read_fml
from tdcflc.fuzzy.operators import EXACT_AGG, EXACT_IMP, Sampling
from tdcflc.fuzzy.paper import paper_fis
from tdcflc.fuzzy.textfile import write_text_atomic

BUILTIN = ("paper", "sign-consistent")
FORMATS = (".fis", ".fcl", ".fml")


def file_format(path: Path, what: str) -> str:
    """The format (".fis", ".fcl", ".fml") named by the suffix of ``path``, else ParameterError."""
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ParameterError(
            f"{what} {path}: the suffix {path.suffix or '(none)'} names no format; valid: "
            ".fis (MATLAB), .fcl (IEC 61131-7), .fml (IEEE 1855)"
        )
    return suffix


def load_system(spec: str, *, sampling: Sampling = "exact", block: str | None = None) -> FisFile:
    """The system named by ``spec``, with the reader's notes (see :class:`FisFile`); ``block``
    names the function block of an FCL file (default: the first)."""
    if block is not None and Path(spec).suffix.lower() != ".fcl":
        raise ParameterError(f"--block names an FCL function block; {spec!r} is no .fcl file")
    if spec in BUILTIN:
        fis = paper_fis(spec)
        return FisFile(
            fis=replace(fis, sampling=sampling) if sampling != "exact" else fis, notes=()
        )
    path = Path(spec)
    if path.suffix.lower() == ".fcl":
        return read_fcl(path, sampling=sampling, block=block, with_notes=True)
    if path.suffix.lower() == ".fml":
        return read_fml(path, sampling=sampling, with_notes=True)
    if not path.exists() and path.suffix.lower() != ".fis":
        raise ParameterError(
            f"{spec!r} is neither a built-in system ({', '.join(BUILTIN)}) nor an existing file"
        )
    return read_fis(path, sampling=sampling, with_notes=True)


def save_system(fis, path: str | Path, *, overwrite: bool = False, flag: str = "overwrite=True"):
    """Write ``fis`` in the format its suffix names (atomically; an existing file needs
    ``overwrite``; ``flag`` names that switch in the message); returns the path."""
    path = Path(path)
    writer = {".fis": fis_text, ".fcl": fcl_text, ".fml": fml_text}[file_format(path, "output")]
    text = writer(fis)
    return write_text_atomic(path, text, overwrite=overwrite, flag=flag)


def describe(loaded: FisFile) -> list[str]:
    """Lines of ``tdcflc fis info``: type, operators, variables, rules, what was tolerated."""
    fis = loaded.fis
    lines = [
        f"{fis.name}: {fis.fis_type}, {fis.n_inputs} inputs, {fis.n_outputs} outputs, "
        f"{len(fis.rules)} rules",
        f"and={fis.and_method} or={fis.or_method} implication={fis.implication} "
        f"aggregation={fis.aggregation} defuzzification={fis.defuzzification}",
    ]
    if fis.fis_type == "mamdani":
        exact = fis.sampling == "exact"
        path = (
            "MATLAB's sampled defuzzification"
            if not exact
            else "exact centroid"
            if fis.implication in EXACT_IMP and fis.aggregation in EXACT_AGG
            else "dense trapezoid rule (20,001 samples) for these operators"
        )
        lines.append(f"evaluation: {path}")
    for role, variables in (("input", fis.inputs), ("output", fis.outputs)):
        for var in variables:
            sets = ", ".join(f"{n} {mf.kind}{list(mf.params)}" for n, mf in var.sets)
            lines.append(f"  {role} {var.name} {list(var.range)}: {sets}")
    lines += [f"  R{k}: {text}" for k, text in enumerate(fis.rule_texts(), 1)]
    if loaded.notes:
        lines.append("tolerated while reading:")
        lines += [f"  {note}" for note in loaded.notes]
    else:
        lines.append("tolerated while reading: nothing")
    return lines
