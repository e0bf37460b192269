"""bed.h5, final.h5 and checkpoints: a saved state, the particles apart from the engine's internals.

`State.particles` is one row per particle: id, species (0 grain, 1 rod sphere), radius, mass,
kinematic (1 for the rod's prescribed spheres), position x y z, velocity vx vy vz, angular
velocity wx wy wz, force fx fy fz and torque tx ty tz, in SI. What the engine needs to continue
bit-identically (pair list, tangential history, positions at the last neighbour build) is in
`State.internals` (by dataset name), read only when asked for. Format 3 files keep them in the
groups /rod and /engine; older files have every dataset at the root (both are read).
"""
import h5py
import numpy as np
import pandas as pd

from .fields import _text

# (dataset, column names) of the per-particle data a user works with.
_VECTORS = {
    "position": ("x", "y", "z"),
    "velocity": ("vx", "vy", "vz"),
    "angular_velocity": ("wx", "wy", "wz"),
    "force": ("fx", "fy", "fz"),
    "torque": ("tx", "ty", "tz"),
}
_SCALARS = ("id", "species", "radius", "mass", "kinematic")


class State:
    def __init__(self, path):
        self.path = str(path)
        with h5py.File(path, "r") as h:
            self.attrs = {k: _text(v) for k, v in h.attrs.items()}
            # Format 3: /particles, /rod, /engine; formats 1-2: every dataset at the root.
            part = h["particles"] if "particles" in h else h
            n = len(part["id"])
            columns, units = {}, {}
            for name in _SCALARS:
                if name in part:
                    columns[name] = part[name][()]
                    units[name] = _text(part[name].attrs.get("unit", "1")) or "1"
            for name, cols in _VECTORS.items():
                if name in part:
                    data = part[name][()]
                    if data.shape != (n, 3):
                        raise ValueError(f"{path}: dataset '{name}' has shape {data.shape}, expected ({n}, 3)")
                    for k, c in enumerate(cols):
                        columns[c] = data[:, k]
                        units[c] = _text(part[name].attrs.get("unit", ""))
            flat, user = part is h, set(_SCALARS) | set(_VECTORS)
            self._internal_names = []

            def internal(name, obj):
                if isinstance(obj, h5py.Dataset) and not (name in user if flat else name.startswith("particles/")):
                    self._internal_names.append(name)

            h.visititems(internal)
        self.particles = pd.DataFrame(columns)
        self.particles.attrs["units"] = units
        self._internals = None

    @property
    def scenario_toml(self):
        """The resolved scenario the state was made with (TOML text), if the file carries it."""
        return self.attrs.get("scenario", "")

    @property
    def step(self):
        return int(self.attrs.get("step", 0))

    @property
    def grains(self):
        """The grains only (species 0)."""
        return self.particles[self.particles["species"] == 0]

    @property
    def rod(self):
        """The rod's spheres only (species 1)."""
        return self.particles[self.particles["species"] == 1]

    @property
    def internals(self):
        """The engine's own datasets (pair list, contact history, neighbour build positions)."""
        if self._internals is None:
            with h5py.File(self.path, "r") as h:
                self._internals = {k.split("/")[-1]: np.asarray(h[k][()]) for k in self._internal_names}
        return self._internals

    def __len__(self):
        return len(self.particles)

    def __repr__(self):
        return f"State({self.path!r}: {len(self.grains)} grains, {len(self.rod)} rod spheres, step {self.step})"


def read_state(path):
    return State(path)
