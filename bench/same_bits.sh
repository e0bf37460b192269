#!/usr/bin/env bash
# Whether two builds give the same bits: the check every refactoring of the engine or the run
# pipeline must pass (docs/ARCHITECTURE.md, "Same bits").
#
#   bench/same_bits.sh DIR_A DIR_B [STEPS]
#
# DIR_A and DIR_B each hold a `rodpull` and a `rodpull_pull_bench` (a build directory, or copies
# of an older build's two binaries). Compared, byte for byte:
#   - the withdrawal-force record (every step) of the small and the full LAMMPS bed at 1 and 2
#     threads, from rodpull_pull_bench (STEPS steps, default 2000);
#   - timeseries.csv, the fields and the final state of `rodpull pull` on the small bed at 1 and
#     2 threads (the default scenario's geometry, STEPS steps), which covers the measurements.
# The LAMMPS peer tier itself is ctest's `peer.*` (tests/peer). Exit 0 when all are identical.
# Environment: RODPULL_SHARED (default build/reference: data/reference unpacked by the build).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${RODPULL_SHARED:-$ROOT/build/reference}
[[ $# -ge 2 ]] || { echo "usage: same_bits.sh DIR_A DIR_B [STEPS]" >&2; exit 2; }
A=$1; B=$2; steps=${3:-2000}
[[ $steps =~ ^[1-9][0-9]*$ ]] || { echo "same_bits: STEPS '$steps' must be a positive integer" >&2; exit 2; }
for d in "$A" "$B"; do
  for exe in rodpull rodpull_pull_bench; do
    [[ -x $d/$exe ]] || { echo "same_bits: '$d/$exe' is not an executable" >&2; exit 2; }
  done
done
for bed in small full; do
  [[ -f $SHARED/peer/lammps/${bed}_settled.data ]] || { echo "same_bits: missing $SHARED/peer/lammps/${bed}_settled.data (build first, or set RODPULL_SHARED)" >&2; exit 2; }
done
work=$(mktemp -d "${TMPDIR:-/tmp}/same_bits.XXXXXX")
trap 'rm -rf "$work"' EXIT
dt=1.0101525445522107e-06
fail=0
same() {  # label file_a file_b
  if cmp -s "$2" "$3"; then echo "same      $1"; else echo "DIFFERENT $1"; fail=1; fi
}
for threads in 1 2; do
  for bed in small full; do
    dc=20; [[ $bed == full ]] && dc=51
    for side in A B; do
      dir=$A; [[ $side == B ]] && dir=$B
      "$dir/rodpull_pull_bench" --data "$SHARED/peer/lammps/${bed}_settled.data" --container-diameter "$dc" \
        --steps "$steps" --threads "$threads" --record "$work/fw_${side}_${bed}_$threads.dat" >/dev/null
    done
    same "Fw record, $bed bed, $threads thread(s), $steps steps" "$work/fw_A_${bed}_$threads.dat" "$work/fw_B_${bed}_$threads.dat"
  done
  for side in A B; do
    dir=$A; [[ $side == B ]] && dir=$B
    "$dir/rodpull" -q pull --bed "$SHARED/peer/lammps/small_settled.data" --out "$work/pull_${side}_$threads" \
      --threads "$threads" --set "withdrawal.travel_m=$(awk -v n="$steps" -v dt="$dt" 'BEGIN {printf "%.10g", n * dt * 0.0009899494937}')" \
      --set output.sample_every=50 --set measure.field_every=200 --set output.checkpoint_every=1000 >/dev/null
  done
  # The columns both builds write, cell for cell (a build may add a column); the others named.
  for side in A B; do
    /usr/bin/python3 - "$work/pull_A_$threads/timeseries.csv" "$work/pull_B_$threads/timeseries.csv" "$side" >"$work/ts_$side.txt" <<'PY'
import csv, sys
a, b = (list(csv.reader(open(f))) for f in sys.argv[1:3])
common = [c for c in a[0] if c in b[0]]
rows = a if sys.argv[3] == "A" else b
idx = [rows[0].index(c) for c in common]
for r in rows:
    print(",".join(r[i] for i in idx))
only = sorted(set(a[0]) ^ set(b[0]))
if only:
    print("# columns of one build only: " + ", ".join(only), file=sys.stderr)
PY
  done
  same "pull timeseries.csv (common columns), small bed, $threads thread(s)" "$work/ts_A.txt" "$work/ts_B.txt"
  # The datasets and their attributes, not the files: HDF5 files carry their library's layout.
  for f in fields.h5 final.h5; do
    for side in A B; do
      /usr/bin/python3 - "$work/pull_${side}_$threads/$f" >"$work/$side.txt" <<'PY'
import hashlib, sys
import h5py
def show(name, obj):
    attrs = {k: obj.attrs[k] for k in sorted(obj.attrs)}
    data = hashlib.sha256(obj[()].tobytes()).hexdigest() if isinstance(obj, h5py.Dataset) else ""
    print(name, data, attrs)
with h5py.File(sys.argv[1], "r") as h:
    show("/", h)
    h.visititems(show)
PY
    done
    same "pull $f, small bed, $threads thread(s)" "$work/A.txt" "$work/B.txt"
  done
  # result.json without the keys that are timings.
  for side in A B; do
    /usr/bin/python3 -c 'import json,sys; print(json.dumps(json.load(open(sys.argv[1])), sort_keys=True, indent=1))' \
      "$work/pull_${side}_$threads/result.json" >"$work/result_$side.json"
  done
  same "pull result.json, small bed, $threads thread(s)" "$work/result_A.json" "$work/result_B.json"
done
exit $fail
