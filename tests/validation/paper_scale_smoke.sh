#!/usr/bin/env bash
# One tiny piece of the paper-scale study end to end (validation/paper_scale.sh, then
# validation/paper_scale_report.py), on a bed 12 mm wide instead of 51 mm: the script's
# preparation, withdrawal and copies, that a second call continues (does nothing more), and
# that the report writes its tables and figures from the copies alone; a second piece on the
# same bed (a paper-length pull's name, 30x and 2 dt) reuses it and gets its own _5d report.
# usage: paper_scale_smoke.sh SOURCE_DIR RODPULL WORK_DIR
set -euo pipefail
src=$1 rodpull=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cat >"$work/table.tsv" <<'TSV'
# piece target_phi_core grain_diameter_m seed speed_factor travel_m container_diameter_m dt_factor
smoke 0.600 1.6e-3 4928459 10 2e-5 0.012 1
long5d_smoke 0.600 1.6e-3 4928459 30 6e-5 0.012 2
TSV
export RODPULL=$rodpull TABLE=$work/table.tsv RUNS=$work/runs RESULTS=$work/results THREADS=1
export RODPULL_CACHE_DIR=$work/cache
export SET="--set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008 \
--set rod.above_m=0.004 --set preparation.relax_block_steps=5000 --set preparation.final_steps=5000"
"$src/validation/paper_scale.sh" smoke
for f in result.json preparation.json prepare_run.json pull_run.json scenario.toml rjam.csv.gz crossings.csv rod.csv \
  timeseries.csv.gz commands.txt; do
  test -s "$work/results/smoke/$f" || { echo "missing $f"; exit 1; }
done
cmp "$work/runs/smoke/pull/result.json" "$work/results/smoke/result.json"
# The bed reached its target on the bed itself.
/usr/bin/python3 - "$work/results/smoke/preparation.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
assert abs(p["phi_core"] - 0.600) <= 0.003, p["phi_core"]
assert p["calibration"]["target_reached"] is True
assert len(p["calibration"]["bed_attempts"]) >= 1
print("phi_core", p["phi_core"], "attempts", len(p["calibration"]["bed_attempts"]))
PY
before=$(wc -l <"$work/results/smoke/commands.txt")
"$src/validation/paper_scale.sh" smoke
after=$(wc -l <"$work/results/smoke/commands.txt")
test "$before" -eq "$after" || { echo "a second call ran commands again"; exit 1; }
"$src/validation/paper_scale.sh" long5d_smoke
grep -q "shared; its preparation is logged" "$work/results/long5d_smoke/commands.txt" ||
  { echo "long5d_smoke prepared a bed of its own"; exit 1; }
grep -q "simulation.time_step_s=2.0203050891044215e-06" "$work/results/long5d_smoke/commands.txt" ||
  { echo "long5d_smoke did not pull at 2 dt"; exit 1; }
/usr/bin/python3 "$src/validation/paper_scale_report.py" "$work/results" "$work/report"
for f in summary.csv claims.md fig6_force_njam_mu.png fig7a_hydro.png fig7b_rjam.png fig7c_radius.png \
  pressure_map.png claims_5d.md paper_length.md fig3_force_records_5d.png fig6_force_njam_mu_5d.png; do
  test -s "$work/report/$f" || { echo "missing report/$f"; exit 1; }
done
grep -c "^| [0-9]" "$work/report/claims.md"
# paper_length.md: the 5 d piece beside the study piece of its bed.
grep -q "| smoke |" "$work/report/paper_length.md" && grep -q "| long5d_smoke |" "$work/report/paper_length.md" ||
  { echo "paper_length.md lacks a piece"; cat "$work/report/paper_length.md"; exit 1; }
echo "paper_scale smoke: ok"
