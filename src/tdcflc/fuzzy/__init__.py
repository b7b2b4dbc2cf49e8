"""tdcflc.fuzzy: Mamdani and Sugeno fuzzy inference (exact, batched, compiled), MATLAB ``.fis``
IEC 61131-7 FCL and IEEE 1855 FML files, C99 export.

One reader and two writers per format: ``read_fis(path_or_text)``, ``write_fis(fis, path)``,
``fis_text(fis)``; ``read_fcl``, ``write_fcl``, ``fcl_text``; ``read_fml``, ``write_fml``,
``fml_text`` (``with_notes=True``: the reader's
notes too). ``load_fis``, ``parse_fis`` and ``parse_fcl`` are deprecated aliases that warn.

>>> from tdcflc.fuzzy import paper_fis
>>> fis = paper_fis()
>>> round(fis.evaluate([0.0, 0.0]), 12)
0.5
"""

from tdcflc.fuzzy.fcl_io import fcl_text, parse_fcl, read_fcl, write_fcl
from tdcflc.fuzzy.fis_io import fis_text, load_fis, parse_fis, read_fis, write_fis
from tdcflc.fuzzy.fis_parse import FisFile
from tdcflc.fuzzy.fml_io import fml_text, read_fml, write_fml
from tdcflc.fuzzy.mamdani import Evaluator, MamdaniFIS
from tdcflc.fuzzy.membership import (
    MembershipFunction,
    gaussmf,
    gbellmf,
    make_mf,
    sigmf,
    trapmf,
    trimf,
)
from tdcflc.fuzzy.paper import paper_fis
from tdcflc.fuzzy.rules import Rule, parse_row, parse_rule
from tdcflc.fuzzy.sugeno import SugenoFIS, SugenoOutputVariable, constant, linear
from tdcflc.fuzzy.variables import InputVariable, OutputVariable

__all__ = [
    "Evaluator",
    "FisFile",
    "InputVariable",
    "MamdaniFIS",
    "MembershipFunction",
    "OutputVariable",
    "Rule",
    "SugenoFIS",
    "SugenoOutputVariable",
    "constant",
    "fcl_text",
    "fis_text",
    "fml_text",
    "gaussmf",
    "gbellmf",
    "linear",
    "load_fis",
    "make_mf",
    "paper_fis",
    "parse_fcl",
    "parse_fis",
    "parse_row",
    "parse_rule",
    "read_fcl",
    "read_fis",
    "read_fml",
    "sigmf",
    "trapmf",
    "trimf",
    "write_fcl",
    "write_fis",
    "write_fml",
]
