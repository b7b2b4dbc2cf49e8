"""The report's section of a led scenario (results.json ``experiments.<name>.led``, written for
a preset whose declared features have ``led``): per controller the follower's lag, intent
accuracy, interaction force, falls, the plant's health and the worst joint's error, and
whether TDC-FLC's advantage over plain TDC holds while led. Reads the results dict only."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from tdcflc.report._mdformat import _DASH, _float, _mapping, _table, md_code

LAG_TARGET_S = 0.224
"""The lag of an admittance-controlled robot follower behind expert leaders (Chen et al.
2015, docs/references.md R31): a reference, not like for like."""


def _ms(x: Any) -> str:
    v = _float(x)
    return _DASH if v is None else f"{1000 * v:.0f}"


def _pct(x: Any) -> str:
    v = _float(x)
    return _DASH if v is None else f"{100 * v:.1f} %"


def _health(c: Mapping[str, Any], key: str) -> str:
    h = c.get("health") or {}
    s = h.get(key) if isinstance(h, Mapping) else None
    return _pct(s.get("mean")) if isinstance(s, Mapping) else _DASH


def led_section(name: str, exp: Mapping[str, Any]) -> list[str]:
    """Markdown lines of experiment ``name``'s led results (empty when it has none)."""
    led = exp.get("led")
    if not isinstance(led, Mapping):
        return []
    ctrls = _mapping(led.get("controllers"), f"experiments.{name}.led.controllers")
    settings = _mapping(exp.get("settings"), f"experiments.{name}.settings")
    summaries = next(iter(settings.values()), {}).get("controllers", {}) if settings else {}
    rows = []
    for c, s in ctrls.items():
        full = summaries.get(c, {}) if isinstance(summaries, Mapping) else {}
        rows.append(
            [
                md_code(c),
                f"{s.get('falls', _DASH)} / {s.get('runs', _DASH)}",
                f"{s.get('steps_taken', _DASH)} / {s.get('step_leads', _DASH)}",
                _pct(s.get("intent_accuracy")),
                f"{_ms(s.get('lag_median_s'))} ({_ms(s.get('lag_p90_s'))})",
                f"{_float(s.get('interaction_force_rms_n')) or 0.0:.3f}",
                _health(full, "support_loaded_fraction"),
                _health(full, "swing_contact_fraction"),
                f"{1000 * (_float(s.get('joint_rms_max_median_rad')) or float('nan')):.2f} / "
                f"{1000 * (_float(s.get('joint_rms_max_rad')) or float('nan')):.2f}",
            ]
        )
    out = [
        f"#### Led by the partner ({md_code(name)})",
        "",
        "Held-out leader seeds (never used in the follower's design). Lag: lead onset to the "
        "swing sole's lift-off above 5 mm, median (90th percentile) over the step leads, "
        f"against the {1000 * LAG_TARGET_S:.0f} ms of a robot follower behind expert leaders "
        "(a reference, not like for like). Loads by the body weight: the stance foot loaded "
        "(>= 25 % W) in single support, the swing foot touching (> 5 % W).",
        "",
        *_table(
            [
                "controller",
                "falls / runs",
                "lift-offs / step leads",
                "intent accuracy",
                "lag median (p90) [ms]",
                "force RMS per hand [N]",
                "stance loaded",
                "swing touching",
                "worst joint RMS [mrad], median / max",
            ],
            rows,
        ),
    ]
    tdc, flc = ctrls.get("tdc"), ctrls.get("tdc-flc")
    if isinstance(tdc, Mapping) and isinstance(flc, Mapping):
        a = _float(tdc.get("joint_rms_max_median_rad"))
        b = _float(flc.get("joint_rms_max_median_rad"))
        if a and b:
            holds = "holds" if b < a else "does not hold"
            out += [
                f"TDC-FLC's advantage over TDC {holds} while led: the worst joint's RMS error "
                f"(median over the runs) {1000 * b:.2f} mrad against {1000 * a:.2f} mrad "
                f"({b / a:.2f} times TDC's).",
                "",
            ]
    return out
