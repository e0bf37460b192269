#!/usr/bin/env bash
# A bed written in state format 2 (one flat group; rodpull 715688a, the small test bed) is still
# read: a withdrawal from it gives, byte for byte, the timeseries that the run which made the bed
# recorded (data/reference/format2_*) in the columns that run wrote (later versions add columns
# at the end), and the Python package reads its particles.
# usage: format2.sh SOURCE_DIR RODPULL WORK_DIR
set -euo pipefail
src=$1 rodpull=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
gunzip -c "$src/data/reference/format2_bed.h5.gz" >"$work/bed.h5"
gunzip -c "$src/data/reference/format2_timeseries.csv.gz" >"$work/expected.csv"
"$rodpull" pull --bed "$work/bed.h5" "$src/data/reference/format2_scenario.toml" --out "$work/out" --threads 1 -q
# The expected file's columns, cut from the new one by position: added columns come last.
ncol=$(head -1 "$work/expected.csv" | tr ',' '\n' | wc -l)
[[ $(head -1 "$work/out/timeseries.csv" | cut -d, -f1-"$ncol") == $(head -1 "$work/expected.csv") ]] ||
  { echo "format2: the first $ncol columns are not those of the expected record" >&2; exit 1; }
cmp <(cut -d, -f1-"$ncol" "$work/out/timeseries.csv") "$work/expected.csv"
PYTHONPATH=$src/python /usr/bin/python3 - "$work/bed.h5" <<'PY'
import sys
import rodpull
s = rodpull.read_state(sys.argv[1])
assert s.attrs["format_version"] == 2 and len(s.grains) == 573 and len(s.rod) == 528, s
assert "pair_shear" in s.internals and "position" not in s.internals
PY
echo "format 2: ok"
