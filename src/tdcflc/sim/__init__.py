"""tdcflc.sim: closed-loop MuJoCo simulation with joint disturbances, experiments, Monte Carlo.

    from tdcflc.sim import ControlGroup, JointDisturbance, Reference, simulate
    result = simulate(model, reference, [ControlGroup(joints=names, controller=ctl)],
                      rng=np.random.default_rng(0), disturbances={"knee": JointDisturbance(...)})
    result.metrics(), result.status, result.failure

- :mod:`tdcflc.sim.disturbances` Coulomb (explicit F_c sgn(qd)), viscous, Simulink white noise.
- :mod:`tdcflc.sim.runner`       the 1 kHz loop (``simulate``, ``Reference``, ``SimResult``).
- :mod:`tdcflc.sim.detect`       fall and divergence criteria.
- :mod:`tdcflc.sim.metrics`      RMS / max error, RMS torque, torque total variation.
- :mod:`tdcflc.sim.experiments`  the presets ``paper-ankle`` and ``whole-body``.
- :mod:`tdcflc.sim.montecarlo`   seeds across processes; :mod:`tdcflc.sim.tuning` the corrections'
  design on training seeds. See docs/sim.md.
"""

from tdcflc.sim.detect import Failure, FailureCriteria
from tdcflc.sim.disturbances import PAPER_DISTURBANCE, JointDisturbance
from tdcflc.sim.runner import ControlGroup, Reference, SimOptions, SimResult, simulate
from tdcflc.sim.servo import PDServo, ServoGains

__all__ = [
    "PAPER_DISTURBANCE",
    "ControlGroup",
    "Failure",
    "FailureCriteria",
    "JointDisturbance",
    "PDServo",
    "Reference",
    "ServoGains",
    "SimOptions",
    "SimResult",
    "simulate",
]
