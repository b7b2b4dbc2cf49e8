"""IEEE 1855-2016 Fuzzy Markup Language (FML): ``read_fml`` / ``write_fml`` / ``fml_text``.

The standard's XML form (names from its published schema, docs/references.md R34)::

    <fuzzySystem xmlns="http://www.ieee1855.org" name="ahn_flc">
      <knowledgeBase>
        <fuzzyVariable name="err" domainleft="-1" domainright="1" type="input">
          <fuzzyTerm name="NB"><trapezoidShape param1="-1" param2="-1" param3="-0.75"
            param4="-0.5"/></fuzzyTerm> ...
        </fuzzyVariable>
        <fuzzyVariable name="u" domainleft="0" domainright="1" type="output"
            accumulation="MAX" defuzzifier="COG" defaultValue="0.5"> ...
      </knowledgeBase>
      <mamdaniRuleBase name="rules" activationMethod="MIN" andMethod="MIN" orMethod="MAX">
        <rule name="R1" connector="and">
          <antecedent><clause><variable>err</variable><term>NB</term></clause> ...</antecedent>
          <consequent><then><clause><variable>u</variable><term>HIGH</term></clause></then>
          </consequent>
        </rule> ...

Mamdani (``fuzzyVariable`` outputs, ``mamdaniRuleBase``) and TSK = Sugeno (``tskVariable``
outputs with ``tskTerm order="0"`` constants or ``order="1"`` linear functions whose
``tskValue`` list is c0 c1 ... cn, ``tskRuleBase``). The mapping of names is
:mod:`tdcflc.fuzzy.fml_names`; the writer is :mod:`tdcflc.fuzzy.fml_write`.

Safety: the text is parsed by the standard library's ``xml.etree`` only after a document with
a DOCTYPE or an ENTITY declaration has been refused, so no entity is ever expanded and nothing
outside the text is fetched (the care of defusedxml). Numbers must be the schema's ``xs:float``
form (``1``, ``-0.5``, ``2.5E-3``), finite.

Read with the schema's defaults where an attribute is missing (``andMethod`` MIN, ``orMethod``
MAX, ``activationMethod`` MIN, ``accumulation`` MAX, ``defuzzifier`` COG, ``combination`` WA,
``defaultValue`` 0, ``connector`` and, ``weight`` 1), except that a rule's ``andMethod`` /
``orMethod`` left out means the rule base's (one pair per system: a rule that names another is
refused). Refused, naming it: Tsukamoto and AnYa systems, ``else`` parts, circular, point-set
(other than linear) and other tools' custom shapes, ``piShape``, modifiers that are not powers
of the membership, several rule bases, outputs with different accumulations or defuzzifiers.
"""

from __future__ import annotations

from os import PathLike
from typing import Literal, overload

from tdcflc.errors import FileFormatError, TdcflcError
from tdcflc.fuzzy.fis_parse import FisFile
from tdcflc.fuzzy.fml_parse import Fail, Reader, parse_xml
from tdcflc.fuzzy.fml_rules import build_system
from tdcflc.fuzzy.fml_write import fml_text, write_fml
from tdcflc.fuzzy.mamdani import MamdaniFIS
from tdcflc.fuzzy.operators import Sampling
from tdcflc.fuzzy.sugeno import SugenoFIS
from tdcflc.fuzzy.textfile import read_source


def fml_from_text(
    text: str,
    *,
    source: str = "<fml>",
    sampling: Sampling = "exact",
    clip_inputs: bool = True,
    encoding: str = "utf-8",
) -> FisFile:
    """Parse FML text into a :class:`~tdcflc.fuzzy.fis_parse.FisFile` (the system and the
    reader's notes). The engine of :func:`read_fml` (``source`` names the text in messages)."""
    root = parse_xml(text, source)
    notes: list[str] = [] if encoding == "utf-8" else [f"decoded as {encoding}"]
    try:
        fis = build_system(root, Reader(source, notes), sampling, clip_inputs)
    except FileFormatError:
        raise
    except (Fail, TdcflcError) as exc:
        raise FileFormatError(f"{source}: {exc}") from None
    return FisFile(fis=fis, notes=tuple(notes), encoding=encoding)


@overload
def read_fml(
    source: str | PathLike,
    *,
    sampling: Sampling = ...,
    clip_inputs: bool = ...,
    with_notes: Literal[False] = ...,
) -> MamdaniFIS | SugenoFIS: ...
@overload
def read_fml(
    source: str | PathLike,
    *,
    sampling: Sampling = ...,
    clip_inputs: bool = ...,
    with_notes: Literal[True],
) -> FisFile: ...
def read_fml(
    source: str | PathLike,
    *,
    sampling: Sampling = "exact",
    clip_inputs: bool = True,
    with_notes: bool = False,
):
    """Read a Mamdani or TSK (Sugeno) system from an FML file (``.fml``, ``.xml``) or its text.

    Args:
        source: A path (``os.PathLike`` or ``str``) or the FML text itself, as
            :func:`fml_text` returns it (a ``str`` with a line break or a ``<``).
        sampling: ``"exact"`` (default) or ``"matlab"``; Mamdani only.
        clip_inputs: Clip inputs to their ranges.
        with_notes: Return a :class:`~tdcflc.fuzzy.fis_parse.FisFile` (the system and the
            reader's notes on what it tolerated or translated) instead of the system.

    Raises:
        FileFormatError: an unreadable file, a DOCTYPE or ENTITY declaration, text that is not
            XML, or anything FML the engine cannot hold (the message names it).
    """
    text, encoding, name = read_source(source, what=".fml file", text_name="<fml text>", marker="<")
    loaded = fml_from_text(
        text, source=name, sampling=sampling, clip_inputs=clip_inputs, encoding=encoding
    )
    return loaded if with_notes else loaded.fis


__all__ = ["fml_from_text", "fml_text", "read_fml", "write_fml"]
