"""What one closed-loop run logged: :class:`SimResult`, per control tick, with its metrics."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from tdcflc.errors import LookupNameError, ParameterError
from tdcflc.metrics import joint_metrics
from tdcflc.sim.detect import Failure


@dataclass
class SimResult:
    """Everything one run logged, per control tick (arrays of length ``n_done``).

    Joint arrays are ``(n_done, n)`` in the order of ``joint_names`` (the groups concatenated).
    ``tau_applied[k]`` is the torque the actuators applied during tick k (after clamping).
    """

    joint_names: tuple[str, ...]
    dt_s: float
    t_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau_cmd: np.ndarray
    tau_applied: np.ndarray
    coulomb: np.ndarray
    viscous: np.ndarray
    noise: np.ndarray
    s: np.ndarray
    correction: np.ndarray
    qpos: np.ndarray
    cop_xy: np.ndarray
    foot_force_n: np.ndarray
    support_planned: np.ndarray
    support_measured: np.ndarray
    status: str
    failure: Failure | None
    n_steps_planned: int
    wall_time_s: float
    config: dict = field(default_factory=dict)
    health: dict | None = None
    """Plant-health figures of the run (:func:`tdcflc.sim.health.plant_health`), when the
    experiment computed them."""
    sole_height_m: np.ndarray | None = None
    """(n_done, 2) heights [m] of the soles ``feet`` (each foot's lowest point,
    :class:`tdcflc.sim.health.SoleHeights`) at each tick's pose, from
    MuJoCo's own kinematics in the step (NaN where the compiled tick did not log it: a tick
    not stepped, or a run on the general path); None: not logged."""
    cop_margin_m: np.ndarray | None = None
    """(n_done,) signed distance [m] of the CoP to the edge of the support polygon of the loaded
    sole geoms ``feet`` at the tick's pose, every ``MARGIN_EVERY`` ticks with a loaded foot (NaN
    elsewhere; :func:`tdcflc.sim.balance.cop_support_margin`); None: not logged."""
    feet: tuple[tuple[str, ...], tuple[str, ...]] | None = None
    """The run's (left, right) sole geoms, each foot's names (``SimOptions.foot_geoms``): those
    of ``sole_height_m``, ``cop_margin_m`` and the foot forces; None: feet off."""
    logged: bool = True
    """False when the run kept the summary log's window only (``SimOptions.log="summary"`` on
    the compiled tick): the per-tick log arrays are then empty (0 rows; ``t_s`` and the
    reference still have ``n_done``), and the metrics, the plant health and the CoP check come
    from the running sums and counts (``summary``, ``health``, ``cop``)."""
    cop: dict | None = None
    """The CoP check (:func:`tdcflc.sim.balance.cop_support_margin`'s dict) counted as the run
    went (the summary log with ``ClosedLoop.watch_health``); None: from the logs."""
    summary: dict | None = None
    """``{joint: {metric: value}}`` of every controlled joint from the summary log's running
    sums (``SimOptions.log="summary"``, :mod:`tdcflc.sim.summary`): :meth:`metrics` returns it;
    None: the metrics are computed from the logs."""

    @property
    def complete(self) -> bool:
        return self.status == "complete"

    @property
    def n_done(self) -> int:
        return int(self.t_s.size)

    def require_logs(self, what: str) -> None:
        """Raise a ParameterError naming ``what`` when this run kept no whole logs."""
        if not self.logged:
            raise ParameterError(
                f"{what} needs the run's whole logs, but it kept the summary log only "
                "(SimOptions(log='summary')); run it with log='full', or take the figures "
                "counted as it ran (result.metrics(), result.health, result.cop)"
            )

    @property
    def error(self) -> np.ndarray:
        """``q_ref - q`` [rad]."""
        return self.q_ref - self.q

    @property
    def disturbance(self) -> np.ndarray:
        """Total disturbance torque [N m] (Coulomb + viscous + noise)."""
        return self.coulomb + self.viscous + self.noise

    @property
    def base_pos(self) -> np.ndarray:
        return self.qpos[:, 0:3]

    @property
    def base_quat(self) -> np.ndarray:
        return self.qpos[:, 3:7]

    @property
    def real_time_factor(self) -> float:
        return self.n_done * self.dt_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def index(self, joint: str) -> int:
        try:
            return self.joint_names.index(joint)
        except ValueError:
            raise LookupNameError(
                f"joint {joint!r} was not under control; valid: {', '.join(self.joint_names)}"
            ) from None

    def to_json(self, joints: Sequence[str] | None = None) -> dict:
        """Status, failure, simulated time, real-time factor, per-joint metrics and the config
        (JSON-able; the logs themselves are not included)."""
        return {
            "status": self.status,
            "failure": self.failure.to_json() if self.failure else None,
            "simulated_s": self.n_done * self.dt_s,
            "real_time_factor": self.real_time_factor,
            "joints": self.metrics(joints),
            "config": dict(self.config),
        }

    def metrics(self, joints: Sequence[str] | None = None) -> dict[str, dict[str, float]]:
        """Per-joint metrics (:func:`tdcflc.sim.metrics.joint_metrics`) over the logged ticks
        (from the summary log's sums when the run kept one, ``summary``)."""
        names = self.joint_names if joints is None else tuple(joints)
        if self.summary is not None:
            return {j: dict(self.summary[self.joint_names[self.index(j)]]) for j in names}
        e = self.error
        return {
            j: joint_metrics(e[:, self.index(j)], self.tau_applied[:, self.index(j)]) for j in names
        }
