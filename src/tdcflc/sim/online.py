"""The summary log's plant health and CoP check, counted as the run goes (``log="summary"``).

:class:`HealthWatch` says what to count (the joints under test, their sticking friction, the
targets' load thresholds, the soles); :class:`OnlineHealth` holds the counters and
:func:`count_rows` adds a block of final log rows to them (compiled): the stance foot loaded in
single support, both feet loaded in double support, the swing foot in contact, each
single-support phase's highest swing sole, per joint under test the velocity reversals outside
the stick band, the raw sign changes and the ticks the friction sticks, and every
``MARGIN_EVERY`` ticks with a loaded foot the CoP's support margin (least, inside the 1 mm
tolerance). :meth:`OnlineHealth.figures` and :meth:`OnlineHealth.cop` then give the dicts of
:func:`tdcflc.sim.health.plant_health` and :func:`tdcflc.sim.balance.cop_support_margin`
(through the same :func:`tdcflc.sim.health_counts.health_figures`): every count and extreme
exactly, and the servo joints' RMS errors from the summary's compensated sums (<= 1e-12
relative). The reference's own reversals are counted on the reference (an input, not a log).

The loop keeps a window of rows (``ClosedLoop``: :data:`WINDOW_TICKS` ticks and one more)
instead of the whole run's logs, and counts each window once its rows are final.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numba
import numpy as np

from tdcflc.sim.health_counts import DOUBLE, LEFT, RIGHT, HealthCounts, health_figures
from tdcflc.sim.kernels import MARGIN_EVERY

WINDOW_TICKS = 500
"""Ticks per window of the summary log's rows (a multiple of ``MARGIN_EVERY``; the loop
scales it by the contact period)."""
COP_TOLERANCE_M = 1e-3
"""The CoP check's tolerance (:func:`tdcflc.sim.balance.cop_support_margin`'s default)."""

# G (int64): counts and the open phase
G_SINGLE, G_STANCE, G_DOUBLE, G_BOTH, G_TOUCH, G_COPN, G_COPIN, G_PCODE, G_PSTART, G_NPH = range(10)
G_ROWS = 10
# Gf (float64): the open phase's peak, the least CoP margin, thresholds
GF_PMAX, GF_COPMIN, GF_LOADED, GF_TOUCH, GF_TOL, GF_BAND = range(6)
GF_ROWS = 6
# J (nt, 4) int64 per joint under test: reversals, last sign outside the band, sign changes,
# sticks; Jf (nt, 3) float64: the previous tick's sign (NaN: none yet), the stick threshold on
# |Coulomb| (> 0: the friction constraint's torque; 0: |qd| <= band), the joint's column
J_REV, J_LAST, J_SIGN, J_STICK = range(4)
JF_PREV, JF_FC, JF_COL = range(3)


@dataclass(frozen=True, kw_only=True)
class HealthWatch:
    """What a summary-log run counts for its plant health (the arguments of
    :func:`tdcflc.sim.health.plant_health` other than the run)."""

    test_joints: tuple[str, ...]
    sole_heights: object
    """A :class:`tdcflc.sim.health.SoleHeights` (its soles, weight, and a fill-in for a sole
    height the step did not log)."""
    planned_heights_m: np.ndarray
    friction_nm: Mapping[str, float] = field(default_factory=dict)
    targets: object = None
    """:class:`tdcflc.sim.health.HealthTargets` (None: the defaults)."""


@numba.njit(cache=True)
def _sgn(v):  # pragma: no cover - compiled
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    if v == 0.0:
        return 0.0
    return math.nan  # np.sign(NaN)


@numba.njit(cache=True)
def count_rows(r0, r1, k0, sup, L, C, H, M, G, Gf, J, Jf, PH):  # pragma: no cover - compiled
    """Add the window rows r0 .. r1 - 1 (global ticks k0 ..) to the counters: ``sup`` the
    planned support codes (global), ``L`` (6, W, n), ``C`` (W, 5), ``H`` (W, 2), ``M`` (W,)
    the window's logs; ``PH`` (phases, 2) the closed phases' start and peak."""
    loaded_n = Gf[GF_LOADED]
    touch_n = Gf[GF_TOUCH]
    band = Gf[GF_BAND]
    for r in range(r0, r1):
        k = k0 + (r - r0)
        code = sup[k]
        f0 = C[r, 2]
        f1 = C[r, 3]
        l0 = f0 >= loaded_n
        l1 = f1 >= loaded_n
        if code == LEFT or code == RIGHT:
            G[G_SINGLE] += 1
            if l0 if code == LEFT else l1:
                G[G_STANCE] += 1
            if (f1 > touch_n) if code == LEFT else (f0 > touch_n):
                G[G_TOUCH] += 1
        elif code == DOUBLE:
            G[G_DOUBLE] += 1
            if l0 and l1:
                G[G_BOTH] += 1
        # the phases of the planned support (health_counts.swing_peaks: per single support,
        # the swing sole's highest point, NaN if any is NaN)
        if k == 0 or code != G[G_PCODE]:
            if k > 0 and (G[G_PCODE] == LEFT or G[G_PCODE] == RIGHT):
                PH[G[G_NPH], 0] = G[G_PSTART]
                PH[G[G_NPH], 1] = Gf[GF_PMAX]
                G[G_NPH] += 1
            G[G_PCODE] = code
            G[G_PSTART] = k
            Gf[GF_PMAX] = -math.inf
        if code == LEFT or code == RIGHT:
            h = H[r, 1] if code == LEFT else H[r, 0]
            top = Gf[GF_PMAX]
            if top == top and (h > top or h != h):  # np.max: NaN once any is NaN
                Gf[GF_PMAX] = h
        # the CoP check's samples (balance.cop_support_margin, every MARGIN_EVERY ticks)
        if k % MARGIN_EVERY == 0 and (f0 > 0 or f1 > 0):
            if math.isfinite(C[r, 0]) and math.isfinite(C[r, 1]):
                m = M[r]
                least = Gf[GF_COPMIN]
                if G[G_COPN] == 0 or m != m or (least == least and m < least):
                    Gf[GF_COPMIN] = m  # np.min: NaN once any is NaN
                G[G_COPN] += 1
                if m >= -Gf[GF_TOL]:
                    G[G_COPIN] += 1
        for j in range(J.shape[0]):
            i = int(Jf[j, JF_COL])
            qd = L[1, r, i]
            if abs(qd) > band:  # health_counts.reversal_count
                sg = 1 if qd > 0.0 else -1
                if J[j, J_LAST] != 0 and sg != J[j, J_LAST]:
                    J[j, J_REV] += 1
                J[j, J_LAST] = sg
            s = _sgn(qd)
            if s * Jf[j, JF_PREV] < 0.0:
                J[j, J_SIGN] += 1
            Jf[j, JF_PREV] = s
            fc = Jf[j, JF_FC]
            if fc > 0.0:
                if abs(L[4, r, i]) < (1.0 - 1e-3) * fc:
                    J[j, J_STICK] += 1
            elif abs(qd) <= band:
                J[j, J_STICK] += 1


class OnlineHealth:
    """The counters of one run (``watch``: :class:`HealthWatch`; ``names``: the loop's joint
    names; ``support``: its planned support codes, the whole run)."""

    def __init__(self, watch: HealthWatch, names: Sequence[str], support: np.ndarray) -> None:
        from tdcflc.sim.health import HealthTargets, load_thresholds

        self.watch = watch
        self.targets = watch.targets or HealthTargets()
        self.weight_n = float(watch.sole_heights.weight_n)
        loaded_n, touch_n = load_thresholds(self.targets, self.weight_n)
        self.G = np.zeros(G_ROWS, dtype=np.int64)
        self.Gf = np.zeros(GF_ROWS)
        self.Gf[GF_LOADED], self.Gf[GF_TOUCH] = loaded_n, touch_n
        self.Gf[GF_TOL], self.Gf[GF_BAND] = COP_TOLERANCE_M, self.targets.stick_velocity_rad_s
        nt = len(watch.test_joints)
        self.J = np.zeros((nt, 4), dtype=np.int64)
        self.Jf = np.zeros((nt, 3))
        self.Jf[:, JF_PREV] = np.nan
        for j, name in enumerate(watch.test_joints):
            self.Jf[j, JF_FC] = float(dict(watch.friction_nm).get(name, 0.0))
            self.Jf[j, JF_COL] = list(names).index(name)
        self.support = np.ascontiguousarray(support)
        n_phases = 1 + int(np.count_nonzero(np.diff(self.support.astype(np.int64))))
        self.PH = np.zeros((n_phases, 2))
        self.n_ticks = 0

    def add(self, r0: int, r1: int, k0: int, L, C, H, M, qpos, feet) -> None:
        """Count the window rows r0 .. r1 - 1, global ticks k0 ..; the sole heights the step did
        not log (the last tick of a failed run), or all when the loop's ``feet`` are not the
        watch's soles, first from the window's poses ``qpos`` (as
        :func:`tdcflc.sim.health.run_sole_heights` does)."""
        sh = self.watch.sole_heights
        if feet == sh.soles:
            rows = r0 + np.flatnonzero(np.isnan(H[r0:r1, 0]))
        else:
            rows = np.arange(r0, r1)
        if rows.size:
            H[rows] = sh(qpos[rows])
        count_rows(r0, r1, k0, self.support, L, C, H, M, self.G, self.Gf, self.J, self.Jf, self.PH)
        self.n_ticks = k0 + (r1 - r0)

    def counts(self, servo_rms_rad: np.ndarray | None) -> HealthCounts:
        """The :class:`HealthCounts` so far (the open phase closed at the last counted tick)."""
        G, Gf, PH = self.G, self.Gf, self.PH
        peaks = [(float(PH[p, 0]), float(PH[p, 1])) for p in range(int(G[G_NPH]))]
        if self.n_ticks and int(G[G_PCODE]) in (LEFT, RIGHT):
            peaks.append((float(G[G_PSTART]), float(Gf[GF_PMAX])))
        joints = {
            name: {
                "reversals": int(self.J[j, J_REV]),
                "sign_changes": int(self.J[j, J_SIGN]),
                "sticks": int(self.J[j, J_STICK]),
            }
            for j, name in enumerate(self.watch.test_joints)
        }
        return HealthCounts(
            n_ticks=self.n_ticks,
            n_single=int(G[G_SINGLE]),
            n_stance_loaded=int(G[G_STANCE]),
            n_double=int(G[G_DOUBLE]),
            n_both_loaded=int(G[G_BOTH]),
            n_swing_touch=int(G[G_TOUCH]),
            swing_peaks_m=[h for _, h in sorted(peaks)],
            servo_rms_rad=servo_rms_rad,
            joints=joints,
        )

    def figures(self, result, servo_rms_rad: np.ndarray | None) -> dict:
        """The dict of :func:`tdcflc.sim.health.plant_health` of ``result``'s run."""
        w = self.watch
        return health_figures(
            self.counts(servo_rms_rad), result, test_joints=w.test_joints,
            planned_heights_m=w.planned_heights_m, targets=self.targets, weight_n=self.weight_n,
        )  # fmt: skip

    def cop(self) -> dict:
        """The dict of :func:`tdcflc.sim.balance.cop_support_margin` (every
        ``MARGIN_EVERY`` ticks, tolerance 1 mm)."""
        n = int(self.G[G_COPN])
        if not n:
            return {"min_margin_m": math.nan, "fraction_inside": math.nan, "n_samples": 0}
        return {
            "min_margin_m": float(self.Gf[GF_COPMIN]),
            "fraction_inside": int(self.G[G_COPIN]) / n,
            "n_samples": n,
        }
