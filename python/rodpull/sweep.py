"""A sweep directory of `rodpull sweep` (docs/sweep.md): its summary and its runs."""
import json
import pathlib
import tomllib
from functools import cached_property

from .run import Run
from .tables import read_table


class Sweep:
    def __init__(self, path):
        self.path = pathlib.Path(path)
        if not (self.path / "sweep.json").exists():
            raise FileNotFoundError(f"{self.path}: no sweep.json: not a rodpull sweep directory")

    @cached_property
    def plan(self):
        """sweep.json: the axes, the fixed keys and every run's scenario."""
        return json.loads((self.path / "sweep.json").read_text())

    @property
    def axes(self):
        """The swept keys, in the order of the sweep file."""
        return [a["key"] for a in self.plan["axes"]]

    @cached_property
    def summary(self):
        """summary.csv: one row per run (name, status, axis values, every result.json key)."""
        p = self.path / "summary.csv"
        if not p.exists():
            raise FileNotFoundError(f"{p}: not written yet (rodpull sweep --collect {self.path} writes it)")
        return read_table(p)

    @property
    def finished(self):
        s = self.summary
        return s[s["status"] == "finished"]

    @cached_property
    def runs(self):
        """{run name: Run} of every run directory that exists (finished or not)."""
        d = self.path / "runs"
        return {p.name: Run(p) for p in sorted(d.iterdir()) if p.is_dir()} if d.is_dir() else {}

    def scenario(self, name):
        """The resolved scenario of one run (from sweep.json) as a nested dict."""
        for r in self.plan["runs"]:
            if r["name"] == name:
                return tomllib.loads(r["scenario"])
        raise KeyError(f"{self.path}: no run '{name}' (runs: {', '.join(r['name'] for r in self.plan['runs'])})")

    def __repr__(self):
        return f"Sweep({str(self.path)!r}: {len(self.plan['runs'])} runs over {', '.join(self.axes)})"


def load_sweep(path):
    return Sweep(path)
