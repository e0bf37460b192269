"""Run the rodpull command line from Python and get the run or sweep back."""
import os
import pathlib
import shutil
import subprocess

from .run import Run
from .sweep import Sweep


class RodpullError(RuntimeError):
    """rodpull exited with a non-zero status; the message carries its error output."""


def find_binary(rodpull=None):
    """The rodpull executable: the argument, else $RODPULL, else `rodpull` on PATH, else the one
    this package was installed with (PREFIX/bin/rodpull beside PREFIX/share/rodpull/python), else
    the build/rodpull of the source tree this package sits in."""
    up = pathlib.Path(__file__).resolve().parents
    installed = up[4] / "bin" / "rodpull" if len(up) > 4 else None
    candidates = [rodpull, os.environ.get("RODPULL"), shutil.which("rodpull"), installed, up[2] / "build" / "rodpull"]
    for c in candidates:
        if c and pathlib.Path(c).is_file() and os.access(c, os.X_OK):
            return str(c)
    raise RodpullError("rodpull executable not found: pass rodpull=PATH, set $RODPULL, put it on PATH, "
                       "or build the source tree (scripts/build.sh)")


def _settings(set_keys):
    args = []
    for key, value in (set_keys or {}).items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, float):
            value = repr(value)
        args += ["--set", f"{key}={value}"]
    return args


def _call(args, quiet):
    p = subprocess.run(args, capture_output=quiet, text=True)
    if p.returncode != 0:
        detail = (p.stderr or "").strip() if quiet else "(see its output above)"
        raise RodpullError(f"{' '.join(args)} exited with status {p.returncode}: {detail}")


def run(out, scenario=None, set=None, threads=None, command="run", bed=None, rodpull=None, quiet=True):
    """`rodpull run` (or `pull` with bed=...) into `out`; returns the Run.

    set: {key: value} scenario overrides, e.g. {"preparation.target_phi_core": 0.61}.
    """
    if command not in ("run", "pull", "prepare"):
        raise ValueError(f"command '{command}': allowed: run, pull, prepare")
    args = [find_binary(rodpull), command]
    if bed is not None:
        if command != "pull":
            raise ValueError("bed= goes with command='pull'")
        args += ["--bed", str(bed)]
    if scenario is not None:
        args.append(str(scenario))
    args += ["--out", str(out)] + _settings(set)
    if threads is not None:
        args += ["--threads", str(int(threads))]
    _call(args, quiet)
    return Run(out)


def sweep(sweep_file, out, jobs=None, threads=None, rodpull=None, quiet=True):
    """`rodpull sweep SWEEP_FILE --out OUT` (continues a sweep already there); returns the Sweep."""
    args = [find_binary(rodpull), "sweep", str(sweep_file), "--out", str(out)]
    if jobs is not None:
        args += ["--jobs", str(int(jobs))]
    if threads is not None:
        args += ["--threads", str(int(threads))]
    _call(args, quiet)
    return Sweep(out)
