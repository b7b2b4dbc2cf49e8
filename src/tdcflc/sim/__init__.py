"""tdcflc.sim: closed-loop MuJoCo simulation with joint disturbances, experiments, Monte Carlo.

    from tdcflc.sim import ControlGroup, JointDisturbance, Reference, simulate
    result = simulate(model, reference, [ControlGroup(joints=names, controller=ctl)],
                      rng=np.random.default_rng(0), disturbances={"knee": JointDisturbance(...)})
    result.metrics(), result.status, result.failure

- :mod:`tdcflc.sim.disturbances` Coulomb (explicit F_c sgn(qd)), viscous, Simulink white noise.
- :mod:`tdcflc.sim.reference`    the joint reference (``Reference``).
- :mod:`tdcflc.sim.loop`         the 1 kHz loop: ``ClosedLoop`` (tick by tick), ``simulate``.
- :mod:`tdcflc.sim.result`       what a run logged (``SimResult``).
- :mod:`tdcflc.sim.options`      ``ControlGroup``, ``SimOptions``; :mod:`tdcflc.sim.kernels` the
  compiled per-tick work; :mod:`tdcflc.sim.contact` foot forces and CoP.
- :mod:`tdcflc.sim.detect`       fall and divergence criteria.
- :mod:`tdcflc.sim.metrics`      RMS / max error, RMS torque, torque total variation.
- :mod:`tdcflc.sim.presets`      the presets ``paper-ankle`` and ``whole-body`` (data);
  :mod:`tdcflc.sim.experiments` builds and runs them (:mod:`tdcflc.sim.nominal` the nominal
  run: feed-forward, settled start, the states in contact).
- :mod:`tdcflc.sim.mbar`         the model-derived M-bar and the stance-state study.
- :mod:`tdcflc.sim.plant`        a 1-DOF reference plant without MuJoCo.
- :mod:`tdcflc.sim.montecarlo`   one run's summary, and results.json's entries over runs.
- :mod:`tdcflc.sim.tuning`       the corrections' design along the TV trade-off on training seeds
  (:mod:`tdcflc.sim.design_file` the file); :mod:`tdcflc.sim.families` the families as vectors,
  :mod:`tdcflc.sim.scoring` designs scored across processes, :mod:`tdcflc.sim.frontier` the
  Pareto frontier and matched-TV comparisons, :mod:`tdcflc.sim.heldout` the held-out
  comparison. See docs/sim.md.
"""

from tdcflc.sim.detect import Failure, FailureCriteria
from tdcflc.sim.disturbances import PAPER_DISTURBANCE, JointDisturbance
from tdcflc.sim.loop import ClosedLoop, simulate
from tdcflc.sim.options import ControlGroup, SimOptions
from tdcflc.sim.reference import Reference
from tdcflc.sim.result import SimResult
from tdcflc.sim.servo import PDServo, ServoGains

__all__ = [
    "PAPER_DISTURBANCE",
    "ClosedLoop",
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
