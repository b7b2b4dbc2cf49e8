"""IEEE 1855-2016 (FML) names and what they mean in this engine, for :mod:`tdcflc.fuzzy.fml_io`
and :mod:`tdcflc.fuzzy.fml_write`.

Element and attribute names are the standard's published XML schema's (docs/references.md
R34): ``fuzzySystem``, ``knowledgeBase``, ``fuzzyVariable`` (``domainleft``, ``domainright``,
``type``, ``accumulation``, ``defuzzifier``, ``defaultValue``), ``fuzzyTerm`` (``complement``),
the shapes, ``tskVariable`` / ``tskTerm`` (``order``, ``tskValue``), ``mamdaniRuleBase`` /
``tskRuleBase`` (``activationMethod``, ``andMethod``, ``orMethod``), ``rule`` / ``tskRule``
(``connector``, ``weight``), ``antecedent``, ``consequent`` / ``then``, ``tskConsequent`` /
``tskThen``, ``clause`` (``modifier``) / ``tskClause``, ``variable``, ``term``.

What the standard has no name for is written with the schema's own extension label
``custom_...`` (``customShape name="custom_gbellmf"`` with MATLAB's parameters in order,
``accumulation="custom_sum"``, ``combination="custom_wtsum"``, ``modifier="custom_power_4"``,
``modifier="custom_not_very"``), which this reader reads back and other tools may refuse.
"""

from __future__ import annotations

#: The FML namespace (the schema's targetNamespace).
FML_NS = "http://www.ieee1855.org"
#: This package's extension elements (allowed by the schema's ``xs:any namespace="##other"``
#: in ``knowledgeBase``): a TSK output's range and a Sugeno system's aggregation, which FML's
#: ``tskVariable`` cannot hold and which change no output (MATLAB does not clip Sugeno outputs).
EXT_NS = "urn:tdcflc:fml-extension"

#: FML shape element -> (MATLAB kind, parameter attribute count). Parameters map in order,
#: except gaussianShape (param1 = mean c, param2 = sigma; MATLAB gaussmf is [sigma c]).
SHAPES: dict[str, tuple[str, int]] = {
    "triangularShape": ("trimf", 3),
    "trapezoidShape": ("trapmf", 4),
    "rightLinearShape": ("linsmf", 2),
    "leftLinearShape": ("linzmf", 2),
    "gaussianShape": ("gaussmf", 2),
    "sShape": ("smf", 2),
    "zShape": ("zmf", 2),
}
#: MATLAB kind -> FML shape element (the writer's choice; the inverse of SHAPES).
SHAPE_OF_KIND: dict[str, str] = {kind: shape for shape, (kind, _) in SHAPES.items()}
#: Shapes read with a translation (1 on [a, b]; 1 at p only; one-sided Gaussians).
OTHER_SHAPES = (
    "rectangularShape",
    "singletonShape",
    "rightGaussianShape",
    "leftGaussianShape",
    "pointSetShape",
)
#: Shapes the reader refuses, with the reason.
REFUSED_SHAPES: dict[str, str] = {
    "piShape": "its two parameters are not MATLAB's pimf (four) and implementations disagree on "
    "their meaning; write a pimf as customShape custom_pimf",
    "circularDefinition": "a term defined by other terms is not a membership function this "
    "engine holds",
    "pointSetMonotonicShape": "Tsukamoto terms are not supported",
    "customMonotonicShape": "Tsukamoto terms are not supported",
}

#: FML T-norm labels (andMethod, activationMethod) -> engine names. The schema's enumeration
#: spells bounded difference and drastic product ``BSUM`` and ``DRS`` (its comments name
#: equations A.16 / A.17 ``BDIF`` and ``DRP``): in a T-norm position both spellings are read.
TNORM_OF: dict[str, str] = {
    "MIN": "min",
    "PROD": "prod",
    "BDIF": "bounded_difference",
    "BSUM": "bounded_difference",
    "DRP": "drastic_product",
    "DRS": "drastic_product",
    "EPROD": "einstein_product",
    "HPROD": "hamacher_product",
    "NILMIN": "nilpotent_min",
}
TNORM_FML: dict[str, str] = {
    "min": "MIN",
    "prod": "PROD",
    "bounded_difference": "BDIF",
    "drastic_product": "DRP",
    "einstein_product": "EPROD",
    "hamacher_product": "HPROD",
    "nilpotent_min": "NILMIN",
}
#: FML S-norm labels (orMethod, accumulation) -> engine names; ``custom_sum`` is MATLAB's
#: unbounded sum aggregation (no FML name).
SNORM_OF: dict[str, str] = {
    "MAX": "max",
    "PROBOR": "probor",
    "BSUM": "bounded_sum",
    "DRS": "drastic_sum",
    "ESUM": "einstein_sum",
    "HSUM": "hamacher_sum",
    "NILMAX": "nilpotent_max",
}
SNORM_FML: dict[str, str] = {v: k for k, v in SNORM_OF.items()}
SUM_LABEL = "custom_sum"

#: Defuzzifiers (FML's LM / RM: leftmost / rightmost maximum = MATLAB som / lom).
DEFUZZ_OF: dict[str, str] = {
    "COG": "centroid",
    "COA": "bisector",
    "MOM": "mom",
    "LM": "som",
    "RM": "lom",
}
DEFUZZ_FML: dict[str, str] = {v: k for k, v in DEFUZZ_OF.items()}
#: TSK combination: WA (weighted average) = MATLAB wtaver; wtsum has no FML name.
COMBINATION_OF: dict[str, str] = {"WA": "wtaver", "custom_wtsum": "wtsum"}
COMBINATION_FML: dict[str, str] = {v: k for k, v in COMBINATION_OF.items()}

#: FML modifiers that are powers of the membership (A.4, A.6, A.9, A.12, A.13) and their
#: exponents (Octave's hedges are the same powers: 2 very, 3 extremely, 0.5 somewhat).
POWER_OF: dict[str, float] = {
    "very": 2.0,
    "extremely": 3.0,
    "somewhat": 0.5,
    "more_or_less": 1.0 / 3.0,
    "plus": 1.25,
}
MODIFIER_OF_POWER: dict[float, str] = {v: k for k, v in POWER_OF.items()}
#: Modifiers the reader refuses: not a power of the membership (or, for ``any``, no set).
REFUSED_MODIFIERS = ("above", "any", "below", "intensify", "norm", "seldom", "slightly")
CUSTOM_POWER = "custom_power_"
CUSTOM_NOT = "custom_not_"

#: Rule-base kinds the reader refuses.
REFUSED_RULE_BASES = ("tsukamotoRuleBase", "anYaRuleBase")
REFUSED_VARIABLES = ("tsukamotoVariable", "aggregatedFuzzyVariable", "anYaDataCloud")
