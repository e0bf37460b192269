#!/usr/bin/env bash
# A bed written in state format 2 (one flat group; rodpull 715688a, the small test bed) is still
# read: a withdrawal from it gives, byte for byte, the timeseries that the run which made the bed
# recorded (data/reference/format2_*), and the Python package reads its particles.
# usage: format2.sh SOURCE_DIR RODPULL WORK_DIR
set -euo pipefail
src=$1 rodpull=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
gunzip -c "$src/data/reference/format2_bed.h5.gz" >"$work/bed.h5"
gunzip -c "$src/data/reference/format2_timeseries.csv.gz" >"$work/expected.csv"
"$rodpull" pull --bed "$work/bed.h5" "$src/data/reference/format2_scenario.toml" --out "$work/out" --threads 1 -q
cmp "$work/out/timeseries.csv" "$work/expected.csv"
PYTHONPATH=$src/python /usr/bin/python3 - "$work/bed.h5" <<'PY'
import sys
import rodpull
s = rodpull.read_state(sys.argv[1])
assert s.attrs["format_version"] == 2 and len(s.grains) == 573 and len(s.rod) == 528, s
assert "pair_shear" in s.internals and "position" not in s.internals
PY
echo "format 2: ok"
