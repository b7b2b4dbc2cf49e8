"""What a tango run is judged by: intent accuracy, follower lag, interaction force, lift-offs.

* **Intent accuracy**: each lead is matched with the first intent detected between its onset
  and ``match_window_s`` after its end; a step lead is right when the intent's class (and side,
  for side steps and ochos) is the lead's and its length within ``length_tolerance`` (20 %) of
  the lead's; a pause is right when no intent is detected in its window.
* **Lag**: lead onset to step onset, the swing foot's lift-off (its sole's lowest point above
  ``lift_off_m``, 5 mm) of the step planned for the lead's intent.
* **Interaction force RMS**: RMS over the run of each hand's applied lead force magnitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tdcflc.tango.follower import Intent
from tdcflc.tango.leader import Lead, StepClass

LENGTH_TOLERANCE = 0.2
LIFT_OFF_M = 0.005
MATCH_WINDOW_S = 0.15


@dataclass(frozen=True, kw_only=True)
class LeadOutcome:
    lead: Lead
    intent: Intent | None
    right: bool
    why: str
    """'' when right, else what was wrong (class, side, length, missed, spurious)."""


def match_leads(
    leads: tuple[Lead, ...],
    intents: list[Intent],
    *,
    length_tolerance: float = LENGTH_TOLERANCE,
    window_s: float = MATCH_WINDOW_S,
) -> list[LeadOutcome]:
    """Each lead with its intent and whether the follower read it right (module doc)."""
    out = []
    onsets = np.array([i.onset_s for i in intents]) if intents else np.zeros(0)
    for ld in leads:
        lo, hi = ld.onset_s, ld.onset_s + ld.duration_s + window_s
        idx = np.flatnonzero((onsets >= lo) & (onsets <= hi))
        intent = intents[int(idx[0])] if idx.size else None
        if ld.step == StepClass.PAUSE:
            right = intent is None
            why = "" if right else "spurious"
        elif intent is None:
            right, why = False, "missed"
        elif intent.step != ld.step:
            right, why = False, "class"
        elif intent.side != ld.side:
            right, why = False, "side"
        elif abs(intent.length_m - ld.length_m) > length_tolerance * ld.length_m:
            right, why = False, "length"
        else:
            right, why = True, ""
        out.append(LeadOutcome(lead=ld, intent=intent, right=right, why=why))
    return out


def accuracy(outcomes: list[LeadOutcome]) -> float:
    """Share of the leads read right (NaN without leads)."""
    if not outcomes:
        return float("nan")
    return sum(o.right for o in outcomes) / len(outcomes)


def lift_offs(t_s: np.ndarray, sole_height_m: np.ndarray, threshold_m: float = LIFT_OFF_M):
    """Times [s] at which a sole (columns of ``sole_height_m``, (T, 2)) rises above
    ``threshold_m``: a list per column."""
    out = []
    for c in range(sole_height_m.shape[1]):
        above = sole_height_m[:, c] > threshold_m
        rise = np.flatnonzero(above[1:] & ~above[:-1]) + 1
        out.append(t_s[rise])
    return out


def lags(outcomes: list[LeadOutcome], lifts: list[np.ndarray], horizon_s: float = 3.0):
    """Per step lead read as a step: lead onset to the first lift-off (either foot) after
    the intent's detection, within ``horizon_s`` [s]; NaN when none."""
    every = np.sort(np.concatenate(lifts)) if lifts else np.zeros(0)
    res = []
    for o in outcomes:
        if o.lead.step == StepClass.PAUSE or o.intent is None:
            continue
        later = every[(every >= o.intent.onset_s) & (every <= o.lead.onset_s + horizon_s)]
        res.append(float(later[0] - o.lead.onset_s) if later.size else float("nan"))
    return np.array(res)


def force_rms(hand_force_n: np.ndarray) -> float:
    """RMS [N] of the hands' force magnitudes, ``hand_force_n`` (T, 2, 3)."""
    mag = np.linalg.norm(hand_force_n, axis=-1)
    return float(np.sqrt(np.mean(mag**2)))


def led_health(
    support: np.ndarray,
    foot_force_n: np.ndarray,
    sole_height_m: np.ndarray,
    *,
    weight_n: float,
    planned_height_m: float,
    targets=None,
) -> dict:
    """The plant's health of a led run, judged by the body weight as the study's
    (:func:`tdcflc.sim.health.plant_health`: the same keys and shares): ``support`` (T,) the
    planned support codes (``tdcflc.robot.support.SUPPORT_CODES``), ``foot_force_n`` (T, 2)
    the feet's normal forces, ``sole_height_m`` (T, 2), ``planned_height_m`` the swing's
    planned peak [m]. ``clearance_fraction``: the lowest, over the swings, of the swing
    sole's highest point over the planned peak."""
    from tdcflc.sim.health import DOUBLE, LEFT, RIGHT, HealthTargets, failed_targets, phases

    t = targets or HealthTargets()
    loaded_n = max(t.loaded_share * weight_n, t.contact_threshold_n)
    touch_n = max(t.swing_contact_share * weight_n, t.contact_threshold_n)
    sup = np.asarray(support)
    loaded = foot_force_n >= loaded_n
    single = (sup == LEFT) | (sup == RIGHT)
    double = sup == DOUBLE
    stance = np.where(sup == LEFT, loaded[:, 0], loaded[:, 1])
    touching = foot_force_n > touch_n
    swing_touch = np.where(sup == LEFT, touching[:, 1], touching[:, 0])
    peaks = [
        float(sole_height_m[sl, swing].max())
        for code, swing in ((LEFT, 1), (RIGHT, 0))
        for sl in phases(sup, code)
    ]
    frac = float(single.mean()) if sup.size else 0.0
    out = {
        "support_loaded_fraction": float(stance[single].mean()) if single.any() else None,
        "stance_loaded_fraction": float(stance[single].mean()) if single.any() else None,
        "double_loaded_fraction": float((loaded[:, 0] & loaded[:, 1])[double].mean())
        if double.any()
        else None,
        "swing_contact_fraction": float(swing_touch[single].mean()) if single.any() else None,
        "clearance_fraction": min(peaks) / planned_height_m if peaks else None,
        "swing_clearance_m": peaks,
        "single_support_fraction": frac,
        "weight_n": float(weight_n),
        "loaded_threshold_n": float(loaded_n),
        "swing_contact_threshold_n": float(touch_n),
        "servo_rms_max_rad": None,
        "servo_rms_mean_rad": None,
    }
    out["failed_targets"] = failed_targets(out, t, nominal=False)
    return out
