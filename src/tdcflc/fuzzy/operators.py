"""Operator and mode names of the Mamdani engine; their position in each tuple is the code the
compiled kernel uses (:mod:`tdcflc.fuzzy.kernel`)."""

from __future__ import annotations

from typing import Literal

AndMethod = Literal["min", "prod"]
OrMethod = Literal["max", "probor"]
ImpMethod = Literal["min", "prod"]
AggMethod = Literal["max", "sum", "probor"]
DefuzzMethod = Literal["centroid", "bisector", "mom", "som", "lom"]
Sampling = Literal["exact", "matlab"]

AND_METHODS = ("min", "prod")
OR_METHODS = ("max", "probor")
IMP_METHODS = ("min", "prod")
AGG_METHODS = ("max", "sum", "probor")
DEFUZZ_METHODS = ("centroid", "bisector", "mom", "som", "lom")
SAMPLINGS = ("exact", "matlab")
