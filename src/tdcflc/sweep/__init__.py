"""Parameter sweeps over the experiments on Dask, into a resumable Parquet store.

    from tdcflc.sweep import load_spec, run_sweep, ResultStore
    outcome = run_sweep("gains.toml", "sweeps/gains")            # a LocalCluster on this machine
    table = ResultStore("sweeps/gains").table()                   # a pyarrow Table, one row a run

``tdcflc sweep run SPEC.toml --out DIR``, ``tdcflc sweep status DIR``, ``tdcflc sweep report DIR``
(docs/sweep.md).
"""

from tdcflc.sweep.engine import SweepOutcome, SweepSession, run_sweep
from tdcflc.sweep.params import PARAMETERS
from tdcflc.sweep.runs import RunSpec
from tdcflc.sweep.spec import SweepSpec, load_spec, parse_spec, spec_from_dict
from tdcflc.sweep.store import VOLATILE_COLUMNS, ResultStore

__all__ = [
    "PARAMETERS",
    "VOLATILE_COLUMNS",
    "ResultStore",
    "RunSpec",
    "SweepOutcome",
    "SweepSession",
    "SweepSpec",
    "load_spec",
    "parse_spec",
    "run_sweep",
    "spec_from_dict",
]
