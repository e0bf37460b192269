#!/usr/bin/python3
"""Packing fraction in horizontal slabs through the core of prepared beds: whether a deep bed is
compacted by its own weight (denser at the bottom) or packed alike at every height.

    validation/phi_profiles.py BED.h5 [BED.h5 ...] > validation/results/paper_scale/phi_profiles.txt

The core is the annulus 3 Dg away from the rod and from the side wall, and 3 Dg above the floor
and below the fill height (as phi_core); each slab is 5 Dg thick. A grain's whole volume counts in
the slab that holds its centre, which over a slab 5 grains thick errs by the grains cut by its
two faces, a few 1e-3 of phi either way and none on average; phi_core itself (preparation.json)
uses exact sphere-region volumes.
"""
import pathlib
import sys
import tomllib

import h5py
import numpy as np


def profile(path):
    with h5py.File(path) as f:
        scenario = tomllib.loads(f.attrs["scenario"].decode())
        # Newer state files keep the particles in /particles, older ones at the root.
        g = f["particles"] if "particles" in f else f
        x, r, kin = g["position"][:], g["radius"][:], g["kinematic"][:].astype(bool)
    x, r = x[~kin], r[~kin]
    dg = scenario["grains"]["diameter_m"]
    radius = 0.5 * scenario["container"]["diameter_m"]
    fill = scenario["container"]["fill_height_m"]
    rod = scenario["rod"]
    rod_d = rod["ring_diameter_m"] + rod["sphere_diameter_m"]
    r_in, r_out = 0.5 * rod_d + 3 * dg, radius - 3 * dg
    rr = np.hypot(x[:, 0], x[:, 1])
    core = (rr > r_in) & (rr < r_out)
    edges = np.arange(3 * dg, fill - 3 * dg + 1e-12, 5 * dg)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        s = core & (x[:, 2] >= a) & (x[:, 2] < b)
        out.append((a, b, np.sum(4 / 3 * np.pi * r[s] ** 3) / (np.pi * (r_out**2 - r_in**2) * (b - a))))
    return out


def main(paths):
    print("# phi in horizontal slabs of the core (centre-counted; see validation/phi_profiles.py)")
    print("# bed | slabs from the floor: z_low-z_high [mm] phi")
    for path in paths:
        rows = profile(path)
        name = pathlib.Path(path).parent.name
        print(f"{name}: " + "  ".join(f"{a * 1e3:.0f}-{b * 1e3:.0f} {phi:.3f}" for a, b, phi in rows))


if __name__ == "__main__":
    main(sys.argv[1:])
