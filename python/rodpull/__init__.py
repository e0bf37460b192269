"""rodpull's Python side: read run and sweep directories into numpy and pandas, and drive the CLI.

    import rodpull
    r = rodpull.load_run("runs/default-20261224-101500")
    r.timeseries.head()          # pandas DataFrame, SI columns, units in r.timeseries.attrs["units"]
    r.result["force_mean_N"]     # result.json as a dict
    r.fields["R_jam"], r.fields.r, r.fields.z   # fields.h5 arrays on their (z, r') grid
    r.bed.particles              # bed.h5 particles as a DataFrame (engine internals kept apart)
    s = rodpull.load_sweep("runs/sweep-small"); s.summary; s.runs["run-000"]

The formats are documented in docs/outputs.md; this package only reads them (every number is
computed by the C++ engine). Pure Python on Debian's numpy, h5py and pandas.
"""
from .cli import RodpullError, find_binary, run, sweep
from .dumps import DumpFrame, LocalFrame, read_dump, read_local_dump
from .fields import Fields
from .run import Run, load_run
from .state import State, read_state
from .sweep import Sweep, load_sweep
from .tables import read_table, unit_of

__all__ = [
    "DumpFrame", "Fields", "LocalFrame", "RodpullError", "Run", "State", "Sweep", "find_binary", "load_run", "load_sweep",
    "read_dump", "read_local_dump", "read_state", "read_table", "run", "sweep", "unit_of",
]
__version__ = "0.1.0"
