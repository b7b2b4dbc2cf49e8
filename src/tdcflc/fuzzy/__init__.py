"""tdcflc.fuzzy: Mamdani fuzzy inference (exact centroid, batched, compiled), MATLAB ``.fis`` files.

>>> from tdcflc.fuzzy import paper_fis
>>> fis = paper_fis()
>>> round(fis.evaluate([0.0, 0.0]), 12)
0.5
"""

from tdcflc.fuzzy.fis_io import fis_text, parse_fis, read_fis, write_fis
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
from tdcflc.fuzzy.variables import InputVariable, OutputVariable

__all__ = [
    "Evaluator",
    "InputVariable",
    "MamdaniFIS",
    "MembershipFunction",
    "OutputVariable",
    "Rule",
    "fis_text",
    "gaussmf",
    "gbellmf",
    "make_mf",
    "paper_fis",
    "parse_fis",
    "parse_row",
    "parse_rule",
    "read_fis",
    "sigmf",
    "trapmf",
    "trimf",
    "write_fis",
]
