"""LAMMPS-style text dumps (dumps/*.dump): one DataFrame per frame, with its step and box."""
from dataclasses import dataclass, field

import numpy as np
import pandas as pd


@dataclass
class DumpFrame:
    timestep: int
    box: np.ndarray  # [[xlo, xhi], [ylo, yhi], [zlo, zhi]] (m)
    atoms: pd.DataFrame  # columns as the dump's ITEM: ATOMS line names them
    boundary: str = field(default="ff ff ff")


def read_dump(path):
    """Every frame of a text dump as a list of DumpFrame. Raises ValueError naming the line
    where the file stops making sense (a truncated last frame included)."""
    frames = []
    with open(path) as f:
        lines = f.read().splitlines()
    i, n_lines = 0, len(lines)

    def expect(prefix):
        nonlocal i
        if i >= n_lines or not lines[i].startswith(prefix):
            got = lines[i] if i < n_lines else "end of file"
            raise ValueError(f"{path}:{i + 1}: expected '{prefix}', found '{got}'")
        i += 1
        return lines[i - 1]

    while i < n_lines:
        if not lines[i].strip():
            i += 1
            continue
        expect("ITEM: TIMESTEP")
        step = int(lines[i]); i += 1
        expect("ITEM: NUMBER OF ATOMS")
        n = int(lines[i]); i += 1
        header = expect("ITEM: BOX BOUNDS")
        box = np.array([[float(v) for v in lines[i + k].split()[:2]] for k in range(3)])
        i += 3
        columns = expect("ITEM: ATOMS").split()[2:]
        if i + n > n_lines:
            raise ValueError(f"{path}: frame at step {step} declares {n} atoms, the file holds {n_lines - i}")
        data = np.loadtxt(lines[i:i + n], ndmin=2) if n else np.empty((0, len(columns)))
        i += n
        atoms = pd.DataFrame(data, columns=columns)
        for c in ("id", "type"):
            if c in atoms:
                atoms[c] = atoms[c].astype(np.int64)
        frames.append(DumpFrame(step, box, atoms, header[len("ITEM: BOX BOUNDS"):].strip()))
    return frames


@dataclass
class LocalFrame:
    timestep: int
    box: np.ndarray
    entries: pd.DataFrame  # columns as the ITEM: ENTRIES line names them


def read_local_dump(path):
    """Every frame of a LAMMPS `dump local` file (dumps/contacts/step-N.dump: the contact
    network, one row per touching pair) as a list of LocalFrame."""
    with open(path) as f:
        lines = f.read().splitlines()
    frames, i = [], 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        if lines[i] != "ITEM: TIMESTEP" or i + 9 > len(lines) or lines[i + 2] != "ITEM: NUMBER OF ENTRIES" \
                or not lines[i + 8].startswith("ITEM: ENTRIES"):
            raise ValueError(f"{path}:{i + 1}: not a LAMMPS dump local frame")
        step, n = int(lines[i + 1]), int(lines[i + 3])
        box = np.array([[float(v) for v in lines[i + 5 + k].split()[:2]] for k in range(3)])
        columns = lines[i + 8].split()[2:]
        i += 9
        if i + n > len(lines):
            raise ValueError(f"{path}: frame at step {step} declares {n} entries, the file holds {len(lines) - i}")
        data = np.loadtxt(lines[i:i + n], ndmin=2) if n else np.empty((0, len(columns)))
        i += n
        entries = pd.DataFrame(data, columns=columns)
        for c in ("id1", "id2"):
            if c in entries:
                entries[c] = entries[c].astype(np.int64)
        frames.append(LocalFrame(step, box, entries))
    return frames
