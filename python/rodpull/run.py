"""One run directory of `rodpull run`, `pull`, `prepare` or `import-lammps` (docs/outputs.md).

Everything is read when first asked for, so that opening a paper-scale run to look at its force
record does not read its beds. A file the run does not have (fields.h5 of a `prepare`, a bed of a
copied result) gives None, not an error; a file that is there but broken raises.
"""
import json
import pathlib
import tomllib
from functools import cached_property

from .dumps import read_dump, read_local_dump
from .fields import Fields
from .state import State
from .tables import read_table


class Run:
    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(f"{self.path}: not a directory (a run directory of rodpull run/pull)")
        if not any((self.path / f).exists() for f in ("result.json", "timeseries.csv", "bed.h5", "run.json")):
            raise FileNotFoundError(f"{self.path}: no result.json, timeseries.csv, bed.h5 or run.json: "
                                    "not a rodpull run directory")

    def _file(self, name):
        p = self.path / name
        return p if p.exists() else None

    def _json(self, name):
        p = self._file(name)
        return json.loads(p.read_text()) if p else None

    @cached_property
    def scenario(self):
        """The resolved scenario (scenario.toml) as a nested dict: scenario['rod']['depth_m']."""
        p = self._file("scenario.toml")
        return tomllib.loads(p.read_text()) if p else None

    @cached_property
    def timeseries(self):
        """timeseries.csv: one row per sample, SI columns; units in .attrs['units']."""
        p = self._file("timeseries.csv")
        return read_table(p) if p else None

    @cached_property
    def result(self):
        """result.json: the steady force, the normal forces, mu's, the jammed radius, phi."""
        return self._json("result.json")

    @cached_property
    def info(self):
        """run.json: version, commit, threads, wall times, status, resumes."""
        return self._json("run.json")

    @cached_property
    def preparation(self):
        """preparation.json: the bed's packing, its phases and the target search, if prepared here."""
        return self._json("preparation.json")

    @cached_property
    def fields(self):
        p = self._file("fields.h5")
        return Fields(p) if p else None

    @cached_property
    def bed(self):
        """The bed the withdrawal started from (bed.h5)."""
        p = self._file("bed.h5")
        return State(p) if p else None

    @cached_property
    def final(self):
        """The state at the end of the withdrawal (final.h5)."""
        p = self._file("final.h5")
        return State(p) if p else None

    @property
    def dump_files(self):
        d = self.path / "dumps"
        return sorted(d.glob("*.dump")) if d.is_dir() else []

    @cached_property
    def dumps(self):
        """{file stem: [DumpFrame, ...]} of every text dump in dumps/."""
        return {p.stem: read_dump(p) for p in self.dump_files}

    @cached_property
    def contacts(self):
        """{step: DataFrame} of the contact network of each frame (dumps/contacts/step-N.dump):
        id1, id2, the force on id1 from id2 and its normal and tangential parts [N], overlap [m]."""
        d = self.path / "dumps" / "contacts"
        out = {}
        for p in sorted(d.glob("step-*.dump")) if d.is_dir() else []:
            for frame in read_local_dump(p):
                out[frame.timestep] = frame.entries
        return out

    @property
    def name(self):
        return self.path.name

    def value(self, key, default=float("nan")):
        """A number of result.json as a float (NaN when absent or null)."""
        v = (self.result or {}).get(key)
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else default

    def __repr__(self):
        f = self.value("force_mean_N")
        return f"Run({str(self.path)!r}, <F> = {f:.4g} N)" if f == f else f"Run({str(self.path)!r})"


def load_run(path):
    """The run directory at `path` as a Run (its parts are read on first use)."""
    return Run(path)
