#!/usr/bin/python3
"""Stack copies of a settled LAMMPS bed (atom_style sphere data file) on top of each other.

    stack_bed.py IN.data COPIES OUT.data

Copy m is shifted up by m times the bed's height (highest grain top) plus a tenth of a mean
grain diameter, so copies neither overlap nor touch; rod spheres above that height are dropped
(the rod sticks out of the bed, and would pierce the copy above), so the stack holds COPIES rod
segments, one in each copy. The result keeps the bed's composition (grains per rod sphere,
contacts per grain) at COPIES times its size: the cost scaling benchmark (bench/README.md) uses it
to run the same kind of bed from 4e3 to 4e5 particles. Velocities are kept. Ids are renumbered
copy by copy.

The container has one floor, under copy 0. Each copy above rests instead on its own grains that
touched the floor, written as frozen spheres (type 2, which the engines move with the rod, 1e-3
sqrt(g d): about 1e-3 d per sqrt(d/g), nothing over a benchmark's run): every copy then holds the
settled state of the bed, its grains under the same contact forces as on the floor. Without them
the copies fell onto each other's rough surfaces and loaded the ones below with their weight; a
stack of 10 copies then rebuilt its neighbour list every ~130 steps, where the bed rebuilds once
in ~6,000, and after 5,000 steps kept only ~12 % of its listed pairs in contact (the bed: 87 %).
"""
import sys

import numpy as np


def read(path):
    lines = open(path).read().splitlines()
    natoms = int(next(l for l in lines if l.strip().endswith("atoms")).split()[0])
    box = {}
    for l in lines:
        parts = l.split()
        if len(parts) == 4 and parts[2].endswith("lo"):
            box[parts[2][0]] = (float(parts[0]), float(parts[1]))
    a0 = next(i for i, l in enumerate(lines) if l.startswith("Atoms")) + 2
    atoms = np.array([l.split() for l in lines[a0:a0 + natoms]], dtype=float)
    vel = None
    if any(l.startswith("Velocities") for l in lines):
        v0 = next(i for i, l in enumerate(lines) if l.startswith("Velocities")) + 2
        vel = np.array([l.split() for l in lines[v0:v0 + natoms]], dtype=float)
    return atoms, vel, box


def main():
    src, copies, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    atoms, vel, box = read(src)
    grains = atoms[:, 1] == 1
    height = float(np.max(atoms[grains, 6] + 0.5 * atoms[grains, 2]))
    period = height + 0.1 * float(np.mean(atoms[grains, 2]))
    inside = grains | (atoms[:, 6] + 0.5 * atoms[:, 2] <= height)
    atoms = atoms[inside]
    if vel is not None:
        vel = vel[inside]
    n = len(atoms)
    # The grains that the floor carries (bottom below the floor at z = 0, the container's floor).
    on_floor = (atoms[:, 1] == 1) & (atoms[:, 6] - 0.5 * atoms[:, 2] < 0.0)
    blocks, vblocks = [], []
    for m in range(copies):
        a = atoms.copy()
        a[:, 0] = np.arange(1, n + 1) + m * n
        a[:, 6] += m * period
        if m > 0:
            a[on_floor, 1] = 2
        blocks.append(a)
        if vel is not None:
            v = vel.copy()
            v[:, 0] = a[:, 0]
            vblocks.append(v)
    a = np.vstack(blocks)
    zhi = max(box["z"][1] + (copies - 1) * period, float(np.max(a[:, 6])) + 0.01)
    with open(out, "w") as f:
        f.write(f"LAMMPS data file: {copies} stacked copies of {src}\n\n{len(a)} atoms\n2 atom types\n\n")
        f.write(f"{box['x'][0]} {box['x'][1]} xlo xhi\n{box['y'][0]} {box['y'][1]} ylo yhi\n")
        f.write(f"{box['z'][0]} {zhi} zlo zhi\n\nAtoms # sphere\n\n")
        for r in a:
            f.write(f"{int(r[0])} {int(r[1])} {r[2]!r} {r[3]!r} {r[4]!r} {r[5]!r} {r[6]!r} 0 0 0\n")
        if vblocks:
            f.write("\nVelocities\n\n")
            for r in np.vstack(vblocks):
                f.write(f"{int(r[0])} " + " ".join(repr(x) for x in r[1:]) + "\n")


if __name__ == "__main__":
    main()
