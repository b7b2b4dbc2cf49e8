"""The admittance layer reads synthetic leads (the leader's wrench plus sensor noise) against
the leader's known truth: class, side and length."""

import numpy as np
import pytest

from tdcflc.errors import ParameterError
from tdcflc.tango.follower import AdmittanceFollower, FollowerParams, design_length_map
from tdcflc.tango.leader import (
    Lead,
    LeaderParams,
    LeadSchedule,
    StepClass,
    generate_leads,
    pulse,
)
from tdcflc.tango.measures import accuracy, match_leads
from tdcflc.tango.synthetic import HELD_OUT_SEEDS, synthetic_follow

WEIGHT_N = 28.697429421  # our DARWIN's (tdcflc.robot.darwin().weight_n)


def test_each_class_is_read_from_a_clean_lead():
    hands = np.array([[0.1, 0.039, 0.2], [0.1, -0.039, 0.2]])
    cases = [(StepClass.FORWARD, 0), (StepClass.BACK, 0), (StepClass.SIDE, 1),
             (StepClass.SIDE, -1), (StepClass.OCHO, 1), (StepClass.OCHO, -1)]  # fmt: skip
    for step, side in cases:
        lead = Lead(step=step, side=side, length_m=0.03, onset_s=0.1, duration_s=0.3,
                    force_n=0.8)  # fmt: skip
        sched = LeadSchedule((lead,), hand_offset_m=0.039)
        fol = AdmittanceFollower()
        w = np.zeros((2, 6))
        for k in range(800):
            sched.wrench_into(k * 1e-3, w)
            fol.update(k * 1e-3, w, hands)
        assert len(fol.log) == 1, (step, side, fol.log)
        it = fol.log[0]
        assert (it.step, it.side, it.final) == (step, side, True)
        assert 0.1 < it.onset_s < 0.25  # detected within the pulse's rise


def test_held_out_leads_are_read_right():
    """Seeds never used in the length map's design (they start at 1000): at least 90 % of the
    leads read right (class, side and length within 20 %) over 3 dances of 40 s."""
    outcomes = []
    for seed in HELD_OUT_SEEDS[:3]:
        outcomes += synthetic_follow(seed, weight_n=WEIGHT_N, duration_s=40.0)
    steps = [o for o in outcomes if o.lead.step != StepClass.PAUSE]
    assert len(steps) >= 40
    assert accuracy(outcomes) >= 0.9, [o.why for o in outcomes if not o.right]
    # the length read is the lead's within 20 % on every step read with the right class
    for o in steps:
        if o.intent is not None and o.intent.step == o.lead.step:
            assert o.intent.length_m == pytest.approx(o.lead.length_m, rel=0.2)


def test_a_wrong_read_is_counted_wrong():
    """The matching can fail: the truth with its classes rotated is not read right."""
    outcomes = synthetic_follow(HELD_OUT_SEEDS[0], weight_n=WEIGHT_N, duration_s=30.0)
    intents = [o.intent for o in outcomes if o.intent is not None]
    order = list(StepClass)
    wrong = [
        Lead(step=order[(order.index(o.lead.step) + 1) % len(order)], side=o.lead.side,
             length_m=o.lead.length_m, onset_s=o.lead.onset_s, duration_s=o.lead.duration_s,
             force_n=o.lead.force_n)
        for o in outcomes
    ]  # fmt: skip
    assert accuracy(match_leads(tuple(wrong), intents)) < 0.5


def test_the_length_map_is_a_least_squares_line():
    peaks = np.array([0.4, 0.8, 1.2])
    assert design_length_map(peaks, 0.01 + 0.025 * peaks) == pytest.approx((0.01, 0.025))
    with pytest.raises(ParameterError, match="two or more"):
        design_length_map(np.array([1.0]), np.array([0.02]))


def test_bad_parameters_are_refused():
    with pytest.raises(ParameterError, match="release_n"):
        FollowerParams(release_n=0.2, onset_n=0.1)
    with pytest.raises(ParameterError, match="peak_fraction"):
        FollowerParams(peak_fraction=1.2)


def _onset(params, lead, hands):
    sched = LeadSchedule((lead,), hand_offset_m=0.039)
    fol = AdmittanceFollower(params)
    w = np.zeros((2, 6))
    for k in range(800):
        sched.wrench_into(k * 1e-3, w)
        fol.update(k * 1e-3, w, hands)
    assert len(fol.log) == 1
    return fol.log[0].onset_s


def test_the_cusum_reads_the_onset_earlier_than_the_admittance_threshold():
    """A clean raised-cosine lead of 0.42 N (the scaled range's low end): the admittance
    detector's onset is the debounce after the read lead passes 0.1 N; the CUSUM's is where
    the integral of the force above its 0.03 N drift reaches 0.3 N ms, computed here from the
    pulse (both on the 1 ms grid)."""
    hands = np.array([[0.1, 0.039, 0.2], [0.1, -0.039, 0.2]])
    lead = Lead(step=StepClass.FORWARD, side=0, length_m=0.02, onset_s=0.1, duration_s=0.3,
                force_n=0.42)  # fmt: skip
    t = np.arange(800) * 1e-3
    f = np.array([lead.force_n * pulse(x, lead) for x in t])
    g = np.cumsum(np.maximum(f - 0.03, 0.0)) * 1e-3
    expected = t[np.argmax(g > 3e-4)]
    cusum = _onset(FollowerParams(), lead, hands)
    assert cusum == pytest.approx(expected, abs=1.5e-3)
    admittance = _onset(FollowerParams(onset="admittance"), lead, hands)
    assert admittance - cusum > 0.03  # at least 30 ms earlier


def test_one_intent_per_step_lead_and_none_in_the_tails(monkeypatch):
    """Over held-out synthetic dances, the follower emits exactly one intent per step lead
    and none in a pause (a CUSUM that re-armed on the pulse's tail read each lead twice)."""
    import tdcflc.tango.synthetic as syn

    logs = []
    real = syn.match_leads

    def keep(leads, log, **kw):
        logs.append(list(log))
        return real(leads, log, **kw)

    monkeypatch.setattr(syn, "match_leads", keep)
    for seed in HELD_OUT_SEEDS[:2]:
        leads = generate_leads(30.0, rng=np.random.default_rng(seed), weight_n=WEIGHT_N,
                               params=LeaderParams())  # fmt: skip
        syn.synthetic_follow(seed, weight_n=WEIGHT_N, duration_s=30.0)
        steps = [ld for ld in leads if ld.step != StepClass.PAUSE]
        assert len(logs[-1]) == len(steps)
        for ld, it in zip(steps, logs[-1], strict=True):  # each within its own lead's pulse
            assert ld.onset_s < it.onset_s < ld.onset_s + ld.duration_s


def test_a_bad_onset_detector_is_refused():
    with pytest.raises(ParameterError, match="onset"):
        FollowerParams(onset="threshold")
