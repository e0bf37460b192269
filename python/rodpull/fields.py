"""fields.h5 of a run: the time-averaged pressure around the rod and what is derived from it.

Arrays are on a (depth z, radius r') grid: `P_steady_Pa[i, j]` is the window centred at depth
`z[i]` below the measured free surface and at `r[j]` from the radial origin (attribute
`radial_origin`: the rod axis or the rod surface). Units and descriptions are the file's own
dataset attributes, in `.units` and `.descriptions`.
"""
import h5py
import numpy as np


def _text(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray) and value.shape == ():
        return value.item()
    return value


class Fields:
    """Every dataset of fields.h5 as a numpy array, with the grid's coordinates and the file's
    attributes. `fields["R_jam"]` is an array; `fields.r` and `fields.z` its axes (m)."""

    def __init__(self, path):
        self.path = str(path)
        self.arrays, self.units, self.descriptions = {}, {}, {}
        with h5py.File(path, "r") as h:
            self.attrs = {k: _text(v) for k, v in h.attrs.items()}
            for name, ds in h.items():
                if not isinstance(ds, h5py.Dataset):
                    continue
                self.arrays[name] = ds[()]
                self.units[name] = _text(ds.attrs.get("unit", ""))
                self.descriptions[name] = _text(ds.attrs.get("description", ""))

    @property
    def r(self):
        """Centre r' of each radial window (m), from `radial_origin`."""
        return self.arrays["radius_m"]

    @property
    def z(self):
        """Centre of each depth window below the measured free surface (m)."""
        return self.arrays["depth_m"]

    def __getitem__(self, name):
        return self.arrays[name]

    def __contains__(self, name):
        return name in self.arrays

    def keys(self):
        return self.arrays.keys()

    def grid(self, name):
        """(z, r, values) of a [depth][radius] field, ready for pcolormesh or contour."""
        values = self.arrays[name]
        if values.shape != (len(self.z), len(self.r)):
            raise ValueError(f"{self.path}: '{name}' has shape {values.shape}, not the (z, r') grid "
                             f"({len(self.z)}, {len(self.r)})")
        return self.z, self.r, values

    def __repr__(self):
        return f"Fields({self.path!r}: {len(self.z)} depths x {len(self.r)} radii, {len(self.arrays)} arrays)"
