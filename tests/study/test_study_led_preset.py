"""The led scenario's preset (``partner-tango``): declared with its features (a led scenario,
its controllers, its held-out seeds), made for any robot, refused by the sweep's runs."""

import pytest

from tdcflc.errors import LookupNameError, ParameterError
from tdcflc.study import declaration as D
from tdcflc.study.preset_names import LED_PRESET_NAMES, PRESET_NAMES, STUDY_PRESET_NAMES
from tdcflc.study.presets import LedScenario, get_preset
from tdcflc.tango.synthetic import DESIGN_SEEDS


def test_the_led_preset_is_declared_by_its_features():
    assert STUDY_PRESET_NAMES == PRESET_NAMES + LED_PRESET_NAMES
    d = D.declaration()
    for name in STUDY_PRESET_NAMES:
        led = d["presets"][name]["features"].get("led")
        assert (led is not None) == (name in LED_PRESET_NAMES)
    p = get_preset("partner-tango")
    led = p.features.led
    assert led.controllers == ("tdc", "tdc-flc")
    assert d["presets"]["partner-tango"]["settings"] == {"led": ["tdc", "tdc-flc"]}
    assert p.features.figures == "led"
    # held-out leader seeds only: never one the follower was designed on
    assert not set(led.seeds + led.quick_seeds) & set(DESIGN_SEEDS)
    assert set(p.features.key_joints) <= set(p.test_joints)


def test_the_led_preset_on_op3():
    p = get_preset("partner-tango", "op3")
    assert p.test_joints == p.robot.load().joint_names
    assert p.settings[0].controllers == ("tdc", "tdc-flc")


def test_the_sweep_refuses_a_led_preset():
    from tdcflc.sweep import runs as R

    with pytest.raises(LookupNameError, match="preset 'partner-tango' is unknown"):
        R.resolve("partner-tango", "led", "tdc", 0, {}, quick=True)


def test_bad_led_scenarios_are_refused():
    with pytest.raises(LookupNameError, match="figure_controller"):
        LedScenario(controllers=("tdc",), figure_controller="tdc-flc")
    with pytest.raises(ParameterError, match="seeds"):
        LedScenario(seeds=())
    with pytest.raises(LookupNameError, match="controller"):
        LedScenario(controllers=("tdc", "no-such"))
