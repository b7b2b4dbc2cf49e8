"""The report's led section from a results dict only: the table per controller and the verdict
on TDC-FLC's advantage, which can go either way."""

from tdcflc.report.led_section import led_section


def _exp(tdc_rms, flc_rms):
    def ctrl(rms):
        return {"runs": 2, "falls": 0, "steps_taken": 3, "step_leads": 3, "intent_accuracy": 1.0,
                "lag_median_s": 0.4, "lag_p90_s": 0.41, "interaction_force_rms_n": 0.05,
                "joint_rms_max_rad": rms, "joint_rms_max_median_rad": rms}  # fmt: skip

    health = {"support_loaded_fraction": {"mean": 0.99}, "swing_contact_fraction": {"mean": 0.02}}
    return {
        "settings": {"led": {"controllers": {"tdc": {"health": health}, "tdc-flc": {}}}},
        "led": {"controllers": {"tdc": ctrl(tdc_rms), "tdc-flc": ctrl(flc_rms)}},
    }


def test_the_table_and_the_verdict():
    lines = led_section("partner-tango", _exp(0.004, 0.001))
    text = "\n".join(lines)
    assert (
        "| `tdc` | 0 / 2 | 3 / 3 | 100.0 % | 400 (410) | 0.050 | 99.0 % | 2.0 % | 4.00 / 4.00 |"
        in text
    )
    assert "advantage over TDC holds while led" in text and "(0.25 times TDC's)" in text
    worse = "\n".join(led_section("partner-tango", _exp(0.001, 0.002)))
    assert "does not hold" in worse
    assert led_section("paper-ankle", {"settings": {}}) == []  # no led results: no section
