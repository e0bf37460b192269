"""LAMMPS-style text dumps: particle frames (dumps/withdrawal.dump, `dump custom`) and the
contact network (dumps/contacts/step-N.dump, `dump local`), one DataFrame per frame."""
from dataclasses import dataclass, field

import numpy as np
import pandas as pd


@dataclass
class DumpFrame:
    timestep: int
    box: np.ndarray  # [[xlo, xhi], [ylo, yhi], [zlo, zhi]] (m)
    atoms: pd.DataFrame  # columns as the dump's ITEM: ATOMS line names them
    boundary: str = field(default="ff ff ff")


@dataclass
class LocalFrame:
    timestep: int
    box: np.ndarray
    entries: pd.DataFrame  # columns as the ITEM: ENTRIES line names them


def _frames(path, count_item, rows_item, integer_columns):
    """(step, box, boundary, DataFrame) of every frame; ValueError naming the line where the file
    stops making sense (a truncated last frame included)."""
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
        step = int(lines[i])
        i += 1
        expect(count_item)
        n = int(lines[i])
        i += 1
        header = expect("ITEM: BOX BOUNDS")
        box = np.array([[float(v) for v in lines[i + k].split()[:2]] for k in range(3)])
        i += 3
        columns = expect(rows_item).split()[2:]
        if i + n > n_lines:
            raise ValueError(f"{path}: frame at step {step} declares {n} rows, the file holds {n_lines - i}")
        data = np.loadtxt(lines[i:i + n], ndmin=2) if n else np.empty((0, len(columns)))
        i += n
        table = pd.DataFrame(data, columns=columns)
        for c in integer_columns:
            if c in table:
                table[c] = table[c].astype(np.int64)
        yield step, box, header[len("ITEM: BOX BOUNDS"):].strip(), table


def read_dump(path):
    """Every frame of a text particle dump as a list of DumpFrame."""
    return [DumpFrame(step, box, atoms, bounds)
            for step, box, bounds, atoms in _frames(path, "ITEM: NUMBER OF ATOMS", "ITEM: ATOMS", ("id", "type"))]


def read_local_dump(path):
    """Every frame of a LAMMPS `dump local` file (the contact network: one row per touching pair)
    as a list of LocalFrame."""
    return [LocalFrame(step, box, entries)
            for step, box, _, entries in _frames(path, "ITEM: NUMBER OF ENTRIES", "ITEM: ENTRIES", ("id1", "id2"))]
