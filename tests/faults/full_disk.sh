#!/usr/bin/env bash
# A full disk at every stage of a withdrawal (tests/faults/enospc_shim.c via LD_PRELOAD: the
# process may write BUDGET bytes to files, then every write fails with ENOSPC). For each
# budget the run must end with exit 2 and the system's reason, leave no temporary file and no
# broken file in place, and `rodpull resume` (with the disk free again) must finish the run with
# the same timeseries.csv and result.json as a run that never met the full disk.
# usage: full_disk.sh RODPULL SHIM WORK_DIR
set -euo pipefail
rodpull=$1 shim=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
small=(--threads 1 --set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008
       --set preparation.relax_block_steps=5000 --set preparation.final_steps=5000)
pull=(--set withdrawal.travel_m=2e-5 --set output.checkpoint_every=5000)
"$rodpull" prepare --out "$work/bed" "${small[@]}" >/dev/null 2>&1
"$rodpull" pull --bed "$work/bed/bed.h5" --out "$work/reference" "${small[@]}" "${pull[@]}" >/dev/null 2>&1
# Budgets that fail the run at each kind of write: the copy of the bed, the first dump frame,
# the timeseries, a checkpoint, the field state beside it, the final state.
for budget in 1000 30000 600000 700000 900000 2000000 4000000; do
  run=$work/run_$budget
  set +e
  RODPULL_TEST_WRITE_BUDGET=$budget LD_PRELOAD=$shim "$rodpull" pull --bed "$work/bed/bed.h5" --out "$run" \
    "${small[@]}" "${pull[@]}" >"$work/log_$budget" 2>&1
  rc=$?
  set -e
  grep -q "No space left on device" "$work/log_$budget" || { echo "budget $budget: no reason given"; cat "$work/log_$budget"; exit 1; }
  [[ $rc -eq 2 ]] || { echo "budget $budget: exit $rc, expected 2"; tail -3 "$work/log_$budget"; exit 1; }
  if find "$run" -name '*.tmp-*' | grep -q .; then echo "budget $budget: temporary files left"; exit 1; fi
  # Whatever HDF5 file is in place is whole (the python reader opens every one).
  /usr/bin/python3 -c "
import h5py, pathlib, sys
for p in pathlib.Path(sys.argv[1]).rglob('*.h5'):
    with h5py.File(p, 'r') as f:
        list(f.keys())
" "$run"
  if [[ -f $run/bed.h5 ]]; then
    "$rodpull" resume "$run" --threads 1 >"$work/resume_$budget" 2>&1 || { echo "budget $budget: resume failed"; tail -3 "$work/resume_$budget"; exit 1; }
    cmp "$run/timeseries.csv" "$work/reference/timeseries.csv"
    diff <(grep -v '_wall\|"wall_s"' "$run/result.json") <(grep -v '_wall\|"wall_s"' "$work/reference/result.json")
    echo "budget $budget: exit 2, resumed to the reference's bytes"
  else
    echo "budget $budget: exit 2 before the bed was copied (nothing to resume)"
  fi
done
echo "full disk: ok"
