"""The follower's admittance layer: the sensed hand wrench in, step intents out.

Admittance (per horizontal axis and for the yaw couple): a virtual mass-damper
``m_v v' + d_v v = F`` driven by the sensed lead (``F`` the net hand force, and the yaw couple
over the hands' half distance as a force), whose velocity ``d_v v`` is the lead as the layer
reads it (``m_v / d_v`` its time constant, 30 ms by default). The intent is read from it:

* **onset** (``onset="cusum"``, the default): a one-sided CUSUM (Page 1954) on the sensed
  lead's magnitude ``m`` itself, before the admittance: ``g <- max(0, g + (m - drift) dt)``,
  the onset when ``g`` exceeds ``cusum_threshold_n_s`` (the net force and the couple each
  with its own drift, the larger excess counts). It reads the rising force without the
  admittance's 30 ms lag, and the drift (several times the filtered noise) keeps it quiet
  between leads. (``onset="admittance"``: the read lead's magnitude above ``onset_n`` for
  ``debounce_s``, the first version's detector, 90 ms after a lead's onset.) The class is
  decided then, from the lead's direction summed over the detection window: an ocho when the
  couple exceeds the net force, else forward / back along +-x, side along +-y, whichever axis
  is larger (the side by its sign). An :class:`Intent` with ``final=False`` and the middle
  length is emitted at once, so that the planner can start the weight shift;
* **length**: when the magnitude has fallen below ``peak_fraction`` of its peak (the pulse has
  passed its middle), the length is ``length_offset_m + length_gain_m_per_n x peak`` (the
  admittance's static gain; an ocho's couple has its own offset and gain), both lines fitted
  on design seeds (:func:`design_length_map`), and a refined intent (``final=True``) is
  emitted;
* **release**: the magnitude below ``release_n``: ready for the next lead.

A pause is the absence of a lead: nothing is emitted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from tdcflc.errors import ParameterError, check_positive
from tdcflc.tango.leader import StepClass


@dataclass(frozen=True, kw_only=True)
class Intent:
    """A step the follower has read from the lead."""

    step: StepClass
    side: int
    """+1 left, -1 right (side steps and ochos), else 0."""
    length_m: float
    onset_s: float
    """When the follower detected the lead [s]."""
    final: bool
    """False: the class is known, the length not yet (the middle length stands in)."""
    peak_n: float = float("nan")
    """The lead's peak as read [N] (the length map's input), once final."""


@dataclass(frozen=True, kw_only=True)
class FollowerParams:
    """The admittance layer's settings (module doc).

    The length map's defaults come from :func:`design_length_map` on design seeds 0-19 of
    the default leader on DARWIN (docs/tango.md); held-out seeds are 1000 and up."""

    virtual_mass_kg: float = 0.3
    virtual_damping_n_s_m: float = 10.0
    onset_n: float = 0.1
    debounce_s: float = 0.02
    release_n: float = 0.05
    peak_fraction: float = 0.85
    length_offset_m: float = 0.01055
    length_gain_m_per_n: float = 0.02546
    ocho_offset_m: float = 0.00988
    ocho_gain_m_per_n: float = 0.01766
    default_length_m: float = 0.03
    hand_half_distance_m: float = 0.039
    onset: Literal["cusum", "admittance"] = "cusum"
    """The onset detector (module doc)."""
    cusum_drift_n: float = 0.03
    """The CUSUM's drift [N]: about 4 times the filtered sensor noise of the net force
    (0.02 N per hand, axis and sample, low-passed at 15 Hz: 0.006 N x sqrt(2))."""
    cusum_couple_drift_n: float = 0.08
    """The CUSUM's drift on the couple (as a force) [N]: between leads the robot's own steps
    read up to 0.05 N there (DARWIN, design seed 0, docs/tango.md; the sensing compensates the
    hands' inertia in the force only), under 0.01 N on the net force."""
    cusum_threshold_n_s: float = 0.0003
    """The CUSUM's alarm level [N s] (0.3 N ms)."""

    def __post_init__(self) -> None:
        for name in ("virtual_mass_kg", "virtual_damping_n_s_m", "onset_n", "debounce_s",
                     "release_n", "length_gain_m_per_n", "default_length_m",
                     "hand_half_distance_m", "cusum_drift_n",
                     "cusum_couple_drift_n", "cusum_threshold_n_s"):  # fmt: skip
            check_positive(name, getattr(self, name))
        if self.onset not in ("cusum", "admittance"):
            raise ParameterError(f"onset must be 'cusum' or 'admittance', got {self.onset!r}")
        if not 0 < self.peak_fraction < 1:
            raise ParameterError(f"peak_fraction must be in (0, 1), got {self.peak_fraction!r}")
        if self.release_n >= self.onset_n:
            raise ParameterError(
                f"release_n ({self.release_n}) must be below onset_n ({self.onset_n})"
            )


class AdmittanceFollower:
    """Tick by tick: :meth:`update` takes the sensed wrench and returns a new or refined
    :class:`Intent`, or None."""

    def __init__(self, params: FollowerParams | None = None, *, dt_s: float = 1e-3) -> None:
        self.params = params or FollowerParams()
        check_positive("dt_s", dt_s)
        self.dt_s = float(dt_s)
        self.v = np.zeros(3)
        """Admittance velocities: x, y [m/s] and the couple's [m/s] (as a force over d_v)."""
        self.read = np.zeros(3)
        """The lead as read, d_v v [N]: net force x, y and the couple as a force."""
        self._state = "idle"
        self._above_s = 0.0
        self._sum = np.zeros(3)
        self._peak = 0.0
        self._cusum = 0.0
        self._intent: Intent | None = None
        self.log: list[Intent] = []

    def lead_of(self, wrench: np.ndarray, hands_m: np.ndarray) -> np.ndarray:
        """(3,) net force x, y [N] and the yaw couple over the hands' half distance [N] of
        the (2, 6) world wrench at the hands at ``hands_m`` (2, 3)."""
        f = wrench[0, 0:3] + wrench[1, 0:3]
        mid = 0.5 * (hands_m[0] + hands_m[1])
        tau = wrench[0, 5] + wrench[1, 5]
        for i in range(2):
            r = hands_m[i] - mid
            tau += r[0] * wrench[i, 1] - r[1] * wrench[i, 0]
        return np.array([f[0], f[1], tau / self.params.hand_half_distance_m])

    def update(self, t_s: float, wrench: np.ndarray, hands_m: np.ndarray) -> Intent | None:
        p = self.params
        lead = self.lead_of(wrench, hands_m)
        self.v += self.dt_s * (lead - p.virtual_damping_n_s_m * self.v) / p.virtual_mass_kg
        r = self.read
        r[:] = p.virtual_damping_n_s_m * self.v
        mag = math.hypot(r[0], r[1])
        mag = max(mag, abs(r[2]))
        if self._state == "idle" and p.onset == "cusum":
            excess = self._excess(lead)
            self._cusum = max(0.0, self._cusum + excess * self.dt_s)
            if self._cusum > 0.0:
                self._sum += lead
            else:
                self._sum[:] = 0.0
            if self._cusum > p.cusum_threshold_n_s:
                self._state, self._peak, self._cusum = "active", mag, 0.0
                self._intent = self._classify(self._sum, t_s)
                self._sum[:] = 0.0
                self.log.append(self._intent)
                return self._intent
            return None
        if self._state == "idle":
            if mag > p.onset_n:
                self._above_s += self.dt_s
                self._sum += r
                if self._above_s >= p.debounce_s - 1e-12:
                    self._state, self._peak = "active", mag
                    self._intent = self._classify(self._sum, t_s)
                    self._sum[:] = 0.0
                    self.log.append(self._intent)
                    return self._intent
            else:
                self._above_s, self._sum[:] = 0.0, 0.0
            return None
        if self._state == "active":
            self._peak = max(self._peak, mag)
            if self._peak > p.onset_n and mag < p.peak_fraction * self._peak:
                if self._intent.step == StepClass.OCHO:
                    length = p.ocho_offset_m + p.ocho_gain_m_per_n * self._peak
                else:
                    length = p.length_offset_m + p.length_gain_m_per_n * self._peak
                self._intent = replace(
                    self._intent, length_m=max(length, 0.0), final=True, peak_n=self._peak
                )
                self.log[-1] = self._intent
                self._state = "passing"
                return self._intent
            return None
        # passing: wait for the lead to end (the CUSUM's: the sensed force below its drift
        # too, or it would fire again on the pulse's tail)
        if mag < p.release_n and (p.onset == "admittance" or self._excess(lead) < 0.0):
            self._state, self._above_s, self._cusum = "idle", 0.0, 0.0
        return None

    def _excess(self, lead: np.ndarray) -> float:
        """The sensed lead above the CUSUM's drift [N]: the net force's or the couple's."""
        p = self.params
        return max(math.hypot(lead[0], lead[1]) - p.cusum_drift_n,
                   abs(lead[2]) - p.cusum_couple_drift_n)  # fmt: skip

    def _classify(self, r: np.ndarray, t_s: float) -> Intent:
        p = self.params
        if abs(r[2]) > math.hypot(r[0], r[1]):
            step, side = StepClass.OCHO, int(np.sign(r[2]))
        elif abs(r[0]) >= abs(r[1]):
            step, side = (StepClass.FORWARD if r[0] > 0 else StepClass.BACK), 0
        else:
            step, side = StepClass.SIDE, int(np.sign(r[1]))
        return Intent(step=step, side=side, length_m=p.default_length_m, onset_s=t_s,
                      final=False)  # fmt: skip


def design_length_map(peaks_n: np.ndarray, lengths_m: np.ndarray) -> tuple[float, float]:
    """(offset [m], gain [m/N]) of the least-squares line length = offset + gain x peak."""
    peaks_n, lengths_m = np.asarray(peaks_n, float), np.asarray(lengths_m, float)
    if peaks_n.size < 2 or peaks_n.shape != lengths_m.shape:
        raise ParameterError("design_length_map needs two or more (peak, length) pairs")
    a = np.column_stack([np.ones_like(peaks_n), peaks_n])
    (off, gain), *_ = np.linalg.lstsq(a, lengths_m, rcond=None)
    return float(off), float(gain)
