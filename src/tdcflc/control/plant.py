"""A 1-DOF reference plant for validating the controllers without MuJoCo.

    M q'' + k (q - q_k0) + c q' + Fc sgn(q') + Fv q' + w(t) + d_step(t) = tau        [N m]

- tau is held constant over each control period dt (zero-order hold) and the plant is
  integrated with ``substeps`` fine steps per period (Heun's second-order method for the smooth
  forces, q += h (v + v_new) / 2; exact for a constant acceleration).
- Coulomb friction is ideal (``coulomb_smoothing_rad_s = 0``): while moving it opposes the
  velocity; when the velocity would cross zero inside a fine step the joint stops there, and a
  stopped joint stays stuck while |net other torque| <= Fc (stiction at the Coulomb level).
  With ``coulomb_smoothing_rad_s = v_b > 0`` it is Fc tanh(q' / v_b) instead.
- w(t) is Simulink's band-limited white noise: a Gaussian sample of variance
  ``noise_power / noise_ts`` held for ``noise_ts`` seconds, drawn from the ``rng`` given to
  :func:`simulate`. It changes at the first fine step at or after each multiple of noise_ts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from tdcflc.control.base import check_dt, check_scalar
from tdcflc.errors import ParameterError
from tdcflc.metrics import METRIC_NAMES, joint_metrics


@dataclass(frozen=True, kw_only=True)
class JointPlant:
    """Parameters of the 1-DOF plant (SI units).

    Attributes:
        inertia: M [kg m^2], > 0.
        spring: k [N m/rad], >= 0, about ``spring_ref`` [rad] (the operating angle, SPEC 5).
        damper: c [N m s/rad], >= 0.
        coulomb: Fc [N m], >= 0.
        viscous: Fv [N m s/rad], >= 0.
        coulomb_smoothing_rad_s: 0 = ideal sign with stiction; > 0 = Fc tanh(q'/v_b).
        noise_power: P [N^2 m^2 s] of the band-limited white noise, >= 0.
        noise_ts: T_s [s], its sample time (default 1 ms).
        step_torque: a constant disturbance torque [N m] (on the left-hand side, like w) that
            starts at ``step_time_s`` [s] (default 0 = none).
        substeps: fine integration steps per control period, >= 1.
    """

    inertia: float
    spring: float = 0.0
    spring_ref: float = 0.0
    damper: float = 0.0
    coulomb: float = 0.0
    viscous: float = 0.0
    coulomb_smoothing_rad_s: float = 0.0
    noise_power: float = 0.0
    noise_ts: float = 1e-3
    step_torque: float = 0.0
    step_time_s: float = 0.0
    substeps: int = 20

    def __post_init__(self) -> None:
        check_scalar("inertia", self.inertia)
        for name in ("spring", "damper", "coulomb", "viscous", "coulomb_smoothing_rad_s"):
            check_scalar(name, getattr(self, name), sign=">= 0")
        check_scalar("noise_power", self.noise_power, sign=">= 0")
        check_scalar("noise_ts", self.noise_ts)
        check_scalar("step_time_s", self.step_time_s, sign=">= 0")
        check_scalar("spring_ref", self.spring_ref, sign="any")
        check_scalar("step_torque", self.step_torque, sign="any")
        if (
            isinstance(self.substeps, bool)
            or not isinstance(self.substeps, int)
            or self.substeps < 1
        ):
            raise ParameterError(f"substeps must be an integer >= 1, got {self.substeps!r}")

    def _params(self) -> np.ndarray:
        return np.array(
            [
                self.inertia,
                self.spring,
                self.spring_ref,
                self.damper + self.viscous,
                self.coulomb,
                self.coulomb_smoothing_rad_s,
                self.step_torque,
                self.step_time_s,
            ]
        )


def paper_ankle(inertia: float, **overrides) -> JointPlant:
    """The paper's left-ankle set (section 3.3) on a joint of the given inertia [kg m^2]:
    spring 10 N m/rad about -0.35 rad, damper 0.1, Coulomb 3 N m, viscous 0.05, noise power 0.01
    with T_s = 1 ms."""
    base = dict(
        inertia=inertia,
        spring=10.0,
        spring_ref=-0.35,
        damper=0.1,
        coulomb=3.0,
        viscous=0.05,
        noise_power=0.01,
        noise_ts=1e-3,
    )
    base.update(overrides)
    return JointPlant(**base)


@njit(cache=True)
def _advance(x, tau, t0, dt, nsub, p, noise, noise_ts):  # pragma: no cover - compiled
    """Integrate the plant state x = [q, qd] over one control period with torque tau."""
    m, k, qk0, c, fc, vb, d_step, t_step = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    h = dt / nsub
    q = x[0]
    v = x[1]
    nn = noise.shape[0]
    for i in range(nsub):
        j = int((t0 + i * h) / noise_ts + 1e-9)
        w = noise[j] if j < nn else noise[nn - 1]
        if t0 + i * h >= t_step - 1e-12:
            w += d_step
        f = tau - k * (q - qk0) - c * v - w
        if vb > 0.0:  # smooth friction: Heun (second order)
            a1 = (f - fc * math.tanh(v / vb)) / m
            q1 = q + h * v
            v1 = v + h * a1
            a2 = (tau - k * (q1 - qk0) - c * v1 - w - fc * math.tanh(v1 / vb)) / m
            vn = v + 0.5 * h * (a1 + a2)
        else:
            if v > 0.0:
                fcs = fc
            elif v < 0.0:
                fcs = -fc
            elif abs(f) <= fc:  # stuck: break away only if the other torques exceed Fc
                continue
            else:
                fcs = fc if f > 0.0 else -fc
            # Heun with the friction sign of the current (or starting) motion
            a1 = (f - fcs) / m
            q1 = q + h * v
            v1 = v + h * a1
            a2 = (tau - k * (q1 - qk0) - c * v1 - w - fcs) / m
            vn = v + 0.5 * h * (a1 + a2)
            if vn * fcs < 0.0:  # the velocity reaches zero inside the step: stop there
                vn = 0.0
        q += 0.5 * h * (v + vn)
        v = vn
    x[0] = q
    x[1] = v


@dataclass(frozen=True, kw_only=True)
class Reference:
    """A joint reference sampled at the control period: t [s], q [rad], qd [rad/s], qdd."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def ankle_like_reference(
    duration: float = 4.0, dt: float = 1e-3, *, q0: float = -0.35
) -> Reference:
    """An ankle-pitch-like reference: two 2 s "steps" about the operating angle q0 [rad],

        q(t) = q0 + 0.10 (1 - cos(w t)) + 0.03 sin(2 w t),   w = 2 pi / 2 s,

    i.e. 0.26 rad of travel per step, with four velocity reversals per step (the Coulomb pulses
    of reference/tdc-literature.md 4.1). Analytic velocity and acceleration.
    """
    check_scalar("duration", duration)
    dt = check_dt(dt)
    t = np.arange(round(duration / dt) + 1) * dt
    w = 2.0 * np.pi / 2.0
    q = q0 + 0.10 * (1.0 - np.cos(w * t)) + 0.03 * np.sin(2.0 * w * t)
    qd = 0.10 * w * np.sin(w * t) + 0.06 * w * np.cos(2.0 * w * t)
    qdd = 0.10 * w * w * np.cos(w * t) - 0.12 * w * w * np.sin(2.0 * w * t)
    return Reference(t=t, q=q, qd=qd, qdd=qdd)


@dataclass(frozen=True, kw_only=True)
class PlantRun:
    """The result of :func:`simulate`; arrays are per control sample (length up to T)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    tau_cmd: np.ndarray
    tau_applied: np.ndarray
    disturbance: np.ndarray
    s: np.ndarray
    correction: np.ndarray
    diverged: bool
    diverged_at_s: float | None
    metrics: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        """Tracking error e = q_ref - q [rad]."""
        return self.q_ref - self.q


def run_metrics(e: np.ndarray, tau: np.ndarray, *, diverged: bool) -> dict:
    """RMS and max |e| [rad, deg], RMS torque [N m] and torque total variation [N m]
    (:func:`tdcflc.metrics.joint_metrics`, as in the simulation); NaN when diverged."""
    if diverged or len(e) == 0:
        return {**dict.fromkeys(METRIC_NAMES, float("nan")), "diverged": True}
    return {**joint_metrics(e, tau), "diverged": False}


def simulate(
    plant: JointPlant,
    controller,
    reference: Reference,
    *,
    rng: np.random.Generator,
    torque_limit: float | None = None,
    q0: float | None = None,
    qd0: float | None = None,
    divergence_rad: float = 1.0,
    pass_applied: bool = True,
) -> PlantRun:
    """Run ``controller`` (n = 1) on the plant along ``reference`` at its sample period.

    The state starts on the reference (or at q0, qd0); tau_applied = clip(command, limit) is
    held for one period and given back to the controller at the next sample. The run stops,
    with ``diverged=True``, when |e| exceeds ``divergence_rad`` or the state is not finite.
    ``pass_applied=False`` calls the controller with ``tau_applied=None`` (it then relies on its
    own output; used to show what wrong saturation bookkeeping does).
    """
    if not isinstance(rng, np.random.Generator):
        raise ParameterError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if getattr(controller, "n", None) != 1:
        raise ParameterError(
            f"controller must have n = 1 joint, got n = {getattr(controller, 'n', None)}"
        )
    t = np.asarray(reference.t, dtype=np.float64)
    if t.ndim != 1 or len(t) < 2:
        raise ParameterError(f"reference.t must be 1-D with >= 2 samples, got shape {t.shape}")
    dt = check_dt(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=1e-12):
        raise ParameterError("reference.t must be uniformly sampled")
    for name in ("q", "qd", "qdd"):
        if np.shape(getattr(reference, name)) != t.shape:
            raise ParameterError(f"reference.{name} must have shape {t.shape}")
    lim = math.inf if torque_limit is None else check_scalar("torque_limit", torque_limit)
    check_scalar("divergence_rad", divergence_rad)
    q0 = None if q0 is None else check_scalar("q0 [rad]", q0, sign="any")
    qd0 = None if qd0 is None else check_scalar("qd0 [rad/s]", qd0, sign="any")
    n_t = len(t)
    duration = float(t[-1] - t[0]) + dt
    n_noise = math.ceil(duration / plant.noise_ts) + 2
    sigma = math.sqrt(plant.noise_power / plant.noise_ts)
    noise = rng.normal(0.0, sigma, n_noise) if sigma > 0.0 else np.zeros(n_noise)
    p = plant._params()
    x = np.array(
        [
            reference.q[0] if q0 is None else q0,
            reference.qd[0] if qd0 is None else qd0,
        ]
    )
    out = {k: np.zeros(n_t) for k in ("q", "qd", "tc", "ta", "d", "s", "c")}
    qa, qda = np.zeros(1), np.zeros(1)
    qr, qdr, qddr = np.zeros(1), np.zeros(1), np.zeros(1)
    tau_app = np.zeros(1)
    controller.reset(x[:1].copy(), x[1:].copy(), tau_app)
    has_corr = hasattr(controller, "last_correction")
    diverged_at = None
    k_end = n_t
    nsub = plant.substeps
    rq, rqd, rqdd = reference.q, reference.qd, reference.qdd
    fc, fv = plant.coulomb, plant.viscous
    for k in range(n_t):
        qa[0], qda[0] = x[0], x[1]
        qr[0], qdr[0], qddr[0] = rq[k], rqd[k], rqdd[k]
        if not (math.isfinite(x[0]) and math.isfinite(x[1])) or abs(rq[k] - x[0]) > divergence_rad:
            diverged_at = float(t[k])
            k_end = k
            break
        tau = controller.torque(qa, qda, qr, qdr, qddr, tau_app if pass_applied else None)
        tc = float(tau[0])
        ta = min(max(tc, -lim), lim) if math.isfinite(tc) else tc
        tau_app[0] = ta
        tk = float(t[k] - t[0])
        j = min(int(tk / plant.noise_ts + 1e-9), n_noise - 1)
        out["q"][k], out["qd"][k] = x[0], x[1]
        out["tc"][k], out["ta"][k] = tc, ta
        step = plant.step_torque if tk >= plant.step_time_s - 1e-12 else 0.0
        out["d"][k] = fc * math.copysign(1.0, x[1]) * (x[1] != 0.0) + fv * x[1] + noise[j] + step
        out["s"][k] = controller.s[0]
        out["c"][k] = controller.last_correction[0] if has_corr else 0.0
        if not math.isfinite(ta):
            diverged_at = float(t[k])
            k_end = k
            break
        _advance(x, ta, tk, dt, nsub, p, noise, plant.noise_ts)
    sl = slice(0, k_end)
    diverged = diverged_at is not None
    e = rq[sl] - out["q"][sl]
    return PlantRun(
        t=t[sl],
        q=out["q"][sl],
        qd=out["qd"][sl],
        q_ref=np.asarray(rq[sl]),
        tau_cmd=out["tc"][sl],
        tau_applied=out["ta"][sl],
        disturbance=out["d"][sl],
        s=out["s"][sl],
        correction=out["c"][sl],
        diverged=diverged,
        diverged_at_s=diverged_at,
        metrics=run_metrics(e, out["ta"][sl], diverged=diverged),
    )
