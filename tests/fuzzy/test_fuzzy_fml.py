"""IEEE 1855 FML: every fixture and random systems through FML and back, hand-written FML in the
standard's names against its .fis twin and against the standard's formulas, the refusals
(DOCTYPE / ENTITY, what the engine cannot hold), the writer's names against the schema's."""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
from test_fuzzy_roundtrip import _points, random_system

from tdcflc.app.main import main
from tdcflc.errors import FileFormatError, ParameterError
from tdcflc.fuzzy import fis_text, fml_text, paper_fis, read_fis, read_fml, write_fml
from tdcflc.fuzzy.fml_io import fml_from_text

FIXTURES = Path(__file__).parent / "fixtures"
FIS_FILES = sorted([*FIXTURES.glob("*.fis"), *FIXTURES.glob("wild/*.fis")])

#: Every element and attribute name of the IEEE 1855-2016 schema (docs/references.md R34) for
#: the parts this engine holds.
SCHEMA_NAMES = {
    "fuzzySystem", "knowledgeBase", "fuzzyVariable", "fuzzyTerm", "tskVariable", "tskTerm",
    "tskValue", "mamdaniRuleBase", "tskRuleBase", "rule", "tskRule", "antecedent", "consequent",
    "then", "tskConsequent", "tskThen", "clause", "tskClause", "variable", "term",
    "triangularShape", "trapezoidShape", "rightLinearShape", "leftLinearShape", "gaussianShape",
    "sShape", "zShape", "customShape", "parameter", "name", "domainleft", "domainright", "type",
    "accumulation", "defuzzifier", "defaultValue", "combination", "order", "activationMethod",
    "andMethod", "orMethod", "connector", "weight", "modifier", "param1", "param2", "param3",
    "param4", "value", "xmlns",
}  # fmt: skip


def _probe(fis, n=400, seed=0):
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [rng.uniform(v.range[0], v.range[1], n) for v in fis.inputs]
        if n
        else [[v.range[0], v.range[1]] for v in fis.inputs]
    )


@pytest.mark.parametrize("path", FIS_FILES, ids=lambda p: p.name)
def test_every_fixture_through_fml_evaluates_identically_and_back_to_the_same_fis(path):
    fis = read_fis(path)
    back = read_fml(fml_text(fis))
    # an explicit default equal to the midpoint reads back as None (the same number)
    assert [o.default_value for o in back.outputs] == [o.default_value for o in fis.outputs]
    assert read_fis(fis_text(back)) == read_fis(fis_text(fis))  # .fis -> .fml -> .fis
    if fis.rules:
        x = _probe(fis)
        np.testing.assert_array_equal(np.asarray(back.evaluate(x)), np.asarray(fis.evaluate(x)))


@pytest.mark.parametrize("seed", range(40))
def test_random_systems_round_trip_bit_for_bit(seed):
    fis = random_system(seed)
    back = read_fml(fml_text(fis))
    assert back == fis
    x = _points(fis, seed)
    np.testing.assert_array_equal(np.asarray(back.evaluate(x)), np.asarray(fis.evaluate(x)))


def test_the_paper_fis_is_the_same_object_and_the_names_are_the_schemas():
    for fis in (paper_fis(), read_fis(FIXTURES / "sugeno_mf_zoo_wtsum.fis")):
        text = fml_text(fis)
        if fis.fis_type == "mamdani":
            assert read_fml(text) == fis
        body = text.split("\n", 1)[1]  # after the XML declaration
        tags = set(re.findall(r"<(\w+)[\s/>]", body)) - {"tdc"}
        attrs = set(re.findall(r"\s([\w]+)=\"", body))
        assert tags | attrs <= SCHEMA_NAMES | {"method"}, (tags | attrs) - SCHEMA_NAMES
        assert 'xmlns="http://www.ieee1855.org"' in text


TIPPER_FML = """<?xml version="1.0" encoding="UTF-8"?>
<fuzzySystem name="tipper">
  <knowledgeBase>
    <fuzzyVariable name="service" domainleft="0" domainright="10" type="input">
      <fuzzyTerm name="poor"><leftLinearShape param1="0" param2="5"/></fuzzyTerm>
      <fuzzyTerm name="good"><gaussianShape param1="5" param2="1.5"/></fuzzyTerm>
      <fuzzyTerm name="excellent"><rightLinearShape param1="5" param2="10"/></fuzzyTerm>
    </fuzzyVariable>
    <fuzzyVariable name="food" domainleft="0" domainright="10">
      <fuzzyTerm name="rancid"><rectangularShape param1="0" param2="3"/></fuzzyTerm>
      <fuzzyTerm name="tasty" complement="true"><zShape param1="3" param2="9"/></fuzzyTerm>
    </fuzzyVariable>
    <fuzzyVariable name="tip" domainleft="0" domainright="30" type="output"
        accumulation="PROBOR" defuzzifier="COA" defaultValue="15">
      <fuzzyTerm name="cheap"><triangularShape param1="0" param2="5" param3="10"/></fuzzyTerm>
      <fuzzyTerm name="generous"><trapezoidShape param1="15" param2="20" param3="25"
        param4="30"/></fuzzyTerm>
    </fuzzyVariable>
  </knowledgeBase>
  <mamdaniRuleBase name="rb" activationMethod="PROD" andMethod="PROD" orMethod="MAX">
    <rule name="r1" connector="or" weight="0.8">
      <antecedent>
        <clause modifier="very"><variable>service</variable><term>poor</term></clause>
        <clause><variable>food</variable><term>rancid</term></clause>
      </antecedent>
      <consequent><then><clause><variable>tip</variable><term>cheap</term></clause></then>
      </consequent>
    </rule>
    <rule name="r2" andMethod="PROD">
      <antecedent>
        <clause modifier="somewhat"><variable>service</variable><term>excellent</term></clause>
        <clause modifier="not"><variable>food</variable><term>tasty</term></clause>
      </antecedent>
      <consequent><then><clause><variable>tip</variable><term>generous</term></clause></then>
      </consequent>
    </rule>
  </mamdaniRuleBase>
</fuzzySystem>
"""
#: The same system in MATLAB's terms, written by hand: gaussianShape (c, sigma) is gaussmf
#: [sigma c], rectangular [a b] trapmf [a a b b], the complement of tasty under "not" is tasty.
TIPPER_FIS = """[System]
Name='tipper'
Type='mamdani'
NumInputs=2
NumOutputs=1
NumRules=2
AndMethod='prod'
OrMethod='max'
ImpMethod='prod'
AggMethod='probor'
DefuzzMethod='bisector'

[Input1]
Name='service'
Range=[0 10]
NumMFs=3
MF1='poor':'linzmf',[0 5]
MF2='good':'gaussmf',[1.5 5]
MF3='excellent':'linsmf',[5 10]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='rancid':'trapmf',[0 0 3 3]
MF2='tasty':'zmf',[3 9]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=2
MF1='cheap':'trimf',[0 5 10]
MF2='generous':'trapmf',[15 20 25 30]

[Rules]
1.20 1, 1 (0.8) : 2
3.05 2, 2 (1) : 1
"""


def test_hand_written_fml_equals_its_fis_twin_bit_for_bit():
    loaded = read_fml(TIPPER_FML, with_notes=True)
    assert any("complement" in n for n in loaded.notes)
    twin = read_fis(TIPPER_FIS)
    assert read_fis(fis_text(loaded.fis)) == twin
    x = _probe(twin, 300)
    np.testing.assert_array_equal(loaded.fis.evaluate(x), twin.evaluate(x))


def test_modifiers_are_the_standards_powers_and_the_one_sided_gaussians_its_formula():
    text = TIPPER_FML.replace('modifier="very"', 'modifier="more_or_less"').replace(
        '<gaussianShape param1="5" param2="1.5"/>', '<rightGaussianShape param1="4" param2="1.5"/>'
    )
    fis = read_fml(text)
    assert fis.rules[0].hedge(0) == pytest.approx(1 / 3)
    good = fis.inputs[0].mf("good")
    x = np.linspace(0, 10, 1001)
    want = np.where(x >= 4, 1.0, np.exp(-((x - 4) ** 2) / (2 * 1.5**2)))  # A right Gaussian
    np.testing.assert_allclose(good(x), want, rtol=0, atol=1e-15)
    left = read_fml(text.replace("rightGaussianShape", "leftGaussianShape")).inputs[0].mf("good")
    want = np.where(x <= 4, 1.0, np.exp(-((x - 4) ** 2) / (2 * 1.5**2)))
    np.testing.assert_allclose(left(x), want, rtol=0, atol=1e-15)


TSK_FML = """<fuzzySystem xmlns="http://www.ieee1855.org" name="tsk">
  <knowledgeBase>
    <fuzzyVariable name="a" domainleft="-1" domainright="1" type="input">
      <fuzzyTerm name="n"><leftLinearShape param1="-1" param2="1"/></fuzzyTerm>
      <fuzzyTerm name="p"><rightLinearShape param1="-1" param2="1"/></fuzzyTerm>
    </fuzzyVariable>
    <fuzzyVariable name="b" domainleft="0" domainright="2" type="input">
      <fuzzyTerm name="lo"><triangularShape param1="0" param2="0" param3="2"/></fuzzyTerm>
    </fuzzyVariable>
    <tskVariable name="z" type="output" combination="WA" defaultValue="0">
      <tskTerm name="k" order="0"><tskValue>3</tskValue></tskTerm>
      <tskTerm name="f" order="1"><tskValue>0.5</tskValue><tskValue>2</tskValue>
        <tskValue>-1</tskValue></tskTerm>
    </tskVariable>
  </knowledgeBase>
  <tskRuleBase name="rb" andMethod="PROD" orMethod="PROBOR">
    <tskRule name="r1"><antecedent><clause><variable>a</variable><term>n</term></clause>
      </antecedent><tskConsequent><tskThen><tskClause><variable>z</variable><term>k</term>
      </tskClause></tskThen></tskConsequent></tskRule>
    <tskRule name="r2"><antecedent><clause><variable>a</variable><term>p</term></clause>
      <clause><variable>b</variable><term>lo</term></clause></antecedent><tskConsequent>
      <tskThen><tskClause><variable>z</variable><term>f</term></tskClause></tskThen>
      </tskConsequent></tskRule>
  </tskRuleBase>
</fuzzySystem>"""


def test_tsk_values_are_c0_then_the_inputs_coefficients():
    loaded = read_fml(TSK_FML, with_notes=True)
    fis = loaded.fis
    assert fis.outputs[0].mf("f").params == (2.0, -1.0, 0.5)  # MATLAB linear [c1 c2 c0]
    assert any("holds no range" in n for n in loaded.notes)
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(-1, 1, 200), rng.uniform(0, 2, 200)])
    w1 = (1 - x[:, 0]) / 2
    w2 = (x[:, 0] + 1) / 2 * (1 - x[:, 1] / 2)
    z2 = 0.5 + 2 * x[:, 0] - x[:, 1]
    want = (w1 * 3 + w2 * z2) / (w1 + w2)  # the weighted average by hand
    np.testing.assert_allclose(fis.evaluate(x), want, rtol=1e-14, atol=1e-14)


BAD = {
    "entity": (
        '<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;">]>'
        "<fuzzySystem name='x'>&lol2;</fuzzySystem>",
        "DOCTYPE declaration is refused",
    ),
    "external": ('<!DOCTYPE x SYSTEM "file:///etc/passwd"><x/>', "DOCTYPE"),
    "not xml": ("<fuzzySystem name='x'>\n<knowledgeBase>", "line 2"),
    "root": ("<FuzzyController name='x'/>", "not FML's fuzzySystem"),
    "pi": (TIPPER_FML.replace("rightLinearShape", "piShape"), "piShape is refused"),
    "custom": (
        TIPPER_FML.replace(
            '<rightLinearShape param1="5" param2="10"/>',
            '<customShape name="custom_wave"><parameter value="1"/></customShape>',
        ),
        "custom_wave",
    ),
    "modifier": (TIPPER_FML.replace('"very"', '"intensify"'), "'intensify' is not a power"),
    "rule and": (TIPPER_FML.replace('andMethod="PROD">', 'andMethod="MIN">'), "differs"),
    "else": (TIPPER_FML.replace("</then>", "</then><else/>", 1), "else parts"),
    "tsukamoto": (
        "<fuzzySystem name='x'><knowledgeBase/><tsukamotoRuleBase name='r'/></fuzzySystem>",
        "Tsukamoto",
    ),
    "inf": (TIPPER_FML.replace('domainright="10" type', 'domainright="INF" type'), "xs:float"),
    "underscore": (TIPPER_FML.replace('param2="5"', 'param2="1_0"'), "xs:float"),
    "term": (TIPPER_FML.replace("<term>cheap", "<term>free"), "no set 'free'"),
    "accumulation": (TIPPER_FML.replace("PROBOR", "NSUM"), "accumulation 'NSUM'"),
}


@pytest.mark.parametrize("case", BAD, ids=list(BAD))
def test_refusals_name_what_is_wrong(case):
    text, words = BAD[case]
    t0 = time.process_time()
    with pytest.raises(FileFormatError, match=re.escape(words)):
        read_fml(text)
    assert time.process_time() - t0 < 1.0  # no entity was expanded


def test_a_name_xml_cannot_hold_is_refused_by_the_writer(tmp_path):
    fis = read_fis(TIPPER_FIS.replace("Name='food'", "Name='fo\x01od'"))
    with pytest.raises(ParameterError, match=r"XML 1\.0"):
        fml_text(fis)
    path = write_fml(read_fis(TIPPER_FIS), tmp_path / "t.fml")
    with pytest.raises(ParameterError, match="overwrite"):
        write_fml(read_fis(TIPPER_FIS), path)
    assert read_fml(path) == read_fis(TIPPER_FIS) == fml_from_text(path.read_text()).fis


def test_fis_convert_takes_fml_both_ways(tmp_path, capsys):
    src = FIXTURES / "tipper_sugeno_r2018.fis"
    assert main(["fis", "convert", str(src), str(tmp_path / "t.fml")]) == 0
    assert main(["fis", "convert", str(tmp_path / "t.fml"), str(tmp_path / "t.fis")]) == 0
    assert read_fis(tmp_path / "t.fis") == read_fis(fis_text(read_fis(src)))
    assert main(["fis", "info", str(tmp_path / "t.fml")]) == 0
    assert "sugeno" in capsys.readouterr().out
