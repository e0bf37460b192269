#!/usr/bin/python3
"""The small tables of one run directory that the validation figures are drawn from.

    extract_fields.py RUNDIR OUTDIR

Writes to OUTDIR:
- rjam.csv.gz: one row per (depth, radius) window: depth_m, radius_m, P_hydro_Pa, P_static_Pa,
  P_steady_Pa, R_jam, R_jam_static, R_jam_excess and the grain counts of fields.h5;
- crossings.csv: per depth window the crossing r' and its status for R_jam, the static bed and
  the pull-induced excess (0 found, 1 no excess, 2 beyond the last window, 3 depth not used);
- rod.csv: the pressure on the rod by depth bin, static and over the steady window;
- timeseries.csv.gz: every k-th row of the run's timeseries (at most ~2,000 rows), columns as is.
The two large tables are gzip-compressed (4x smaller; pandas and `zcat` read them as they are):
the study's ~50 pieces must fit the committed results' ~30 MB.
Units are SI, as in the run directory (docs/outputs.md).
"""
import csv
import gzip
import io
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
import rodpull  # noqa: E402


def open_text(path):
    """A text file for writing; a name ending in .gz is gzip-compressed with no time stamp in its
    header, so the same table gives the same bytes (the committed copies diff cleanly)."""
    if str(path).endswith(".gz"):
        return io.TextIOWrapper(gzip.GzipFile(path, "wb", compresslevel=9, mtime=0), newline="")
    return open(path, "w", newline="")


def write(path, header, rows):
    with open_text(path) as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow(["" if isinstance(v, float) and not np.isfinite(v) else (f"{v:.9g}" if isinstance(v, float) else v)
                        for v in r])


def main(run, out):
    run, out = pathlib.Path(run), pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    h = rodpull.load_run(run).fields
    if h is None:
        sys.exit(f"extract_fields: {run} has no fields.h5")
    depth, radius = h["depth_m"][()], h["radius_m"][()]
    cols = {k: h[k][()] for k in ("P_static_Pa", "P_steady_Pa", "R_jam", "R_jam_static", "R_jam_excess",
                                  "P_static_count", "P_steady_count")}
    hydro, hydro_n = h["P_hydro_Pa"][()], h["P_hydro_count"][()]
    rows = []
    for i, z in enumerate(depth):
        for j, r in enumerate(radius):
            rows.append([float(z), float(r), float(hydro[i])] +
                        [float(cols[k][i, j]) for k in ("P_static_Pa", "P_steady_Pa", "R_jam", "R_jam_static",
                                                        "R_jam_excess")] +
                        [int(hydro_n[i]), int(cols["P_static_count"][i, j]), int(cols["P_steady_count"][i, j])])
    write(out / "rjam.csv.gz", ["depth_m", "radius_m", "P_hydro_Pa", "P_static_Pa", "P_steady_Pa", "R_jam",
                             "R_jam_static", "R_jam_excess", "hydro_count", "static_count", "steady_count"], rows)
    names = [("jam", "jam_crossing"), ("static", "jam_static_crossing"), ("excess", "jam_excess_crossing")]
    rows = []
    for i, z in enumerate(depth):
        row = [float(z)]
        for _, ds in names:
            row += [float(h[ds + "_m"][i]), int(h[ds + "_status"][i])]
        rows.append(row)
    header = ["depth_m"]
    for n, _ in names:
        header += [f"{n}_crossing_m", f"{n}_status"]
    write(out / "crossings.csv", header, rows)
    e = h["rod_depth_edges_m"][()]
    write(out / "rod.csv", ["depth_lo_m", "depth_hi_m", "rod_P_static_Pa", "rod_P_steady_Pa"],
          [[float(a), float(b), float(s), float(t)]
           for (a, b), s, t in zip(e, h["rod_P_static_Pa"][()], h["rod_P_steady_Pa"][()])])
    with open(run / "timeseries.csv") as f:
        lines = f.readlines()
    step = max(1, (len(lines) - 1) // 2000)
    keep = [lines[0]] + lines[1::step]
    if keep[-1] != lines[-1]:
        keep.append(lines[-1])
    with open_text(out / "timeseries.csv.gz") as f:
        f.write("".join(keep))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
