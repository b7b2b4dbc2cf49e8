"""tdcflc: time-delay control with a fuzzy logic compensator for humanoid robots.

Sub-packages (data flows one way, top to bottom):

- :mod:`tdcflc.fuzzy`   Mamdani fuzzy inference, MATLAB ``.fis`` files, the paper's FIS.
- :mod:`tdcflc.control` PD, computed torque, TDC + corrections (FLC, IVF, TSM), stability check.
- :mod:`tdcflc.robot`   the DARWIN-OP-based 24-DOF humanoid, built in code as MJCF.
- :mod:`tdcflc.gait`    leg IK, multibody ZMP, the tango walking trajectory and its PSO.
- :mod:`tdcflc.sim`     closed-loop MuJoCo simulation, disturbances, experiments, Monte Carlo.
- :mod:`tdcflc.report`  figures, filmstrip, video and the run report.
"""

from tdcflc.errors import TdcflcError

__version__ = "0.1.0"

__all__ = ["TdcflcError", "__version__"]
