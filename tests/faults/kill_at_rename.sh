#!/usr/bin/env bash
# A pull killed (SIGKILL) at one of its atomic writes — just before or just after a rename puts a
# file in place — and then resumed ends with the very bytes of an uninterrupted pull: the
# timeseries, result.json, final.h5, fields.h5/.vtk, every dump and frame file. Kills at every
# third rename and at each of the last ten (the window between the last checkpoint and the final
# outputs), in both orders. A kill before the run directory has its run.json leaves a directory
# that resume names as such (then `pull --force` starts afresh).
# usage: kill_at_rename.sh RODPULL SHIM WORK_DIR
set -euo pipefail
rodpull=$1 shim=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
small=(--set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008
       --set rod.above_m=0.004 --set preparation.relax_block_steps=5000 --set preparation.final_steps=5000)
pull=(--set withdrawal.travel_m=1.8e-5 --set output.checkpoint_every=2000 --set output.dump_every=5000)
"$rodpull" prepare --out "$work/bed" --threads 1 -q "${small[@]}" >/dev/null
run_pull() { "$rodpull" pull --bed "$work/bed/bed.h5" --out "$1" --threads 1 -q "${small[@]}" "${pull[@]}"; }
RODPULL_TEST_COUNT_RENAMES=$work/count LD_PRELOAD=$shim run_pull "$work/whole" >/dev/null
total=$(cat "$work/count")
echo "an uninterrupted pull makes $total renames"
[[ $total -gt 20 ]] || { echo "too few renames: $total"; exit 1; }

compare() {  # every output file of $1 against the uninterrupted pull
  local dir=$1 f
  for f in timeseries.csv result.json final.h5 fields.h5 fields.vtk bed.h5; do
    cmp -s "$work/whole/$f" "$dir/$f" || { echo "$dir: $f differs"; return 1; }
  done
  diff -r "$work/whole/dumps" "$dir/dumps" >/dev/null || { echo "$dir: dumps differ"; diff -rq "$work/whole/dumps" "$dir/dumps"; return 1; }
  if find "$dir" -name '*.tmp-*' | grep -q .; then echo "$dir: temporary files left"; return 1; fi
}

points=(1 2)
for ((n = 3; n <= total - 10; n += 3)); do points+=("$n"); done
for ((n = total - 9; n <= total; n++)); do points+=("$n"); done
resumed=0 fresh=0
for n in "${points[@]}"; do
  for after in 0 1; do
    dir=$work/killed_${n}_$after
    set +e
    if [[ $after == 1 ]]; then
      RODPULL_TEST_KILL_AT_RENAME=$n RODPULL_TEST_KILL_AFTER=1 LD_PRELOAD=$shim run_pull "$dir" >/dev/null 2>&1
    else
      RODPULL_TEST_KILL_AT_RENAME=$n LD_PRELOAD=$shim run_pull "$dir" >/dev/null 2>&1
    fi
    rc=$?
    set -e
    [[ $rc -eq 137 ]] || { echo "rename $n (after=$after): exit $rc, expected 137 (SIGKILL)"; exit 1; }
    if [[ ! -f $dir/run.json ]]; then
      # Killed before the directory was a run: resume says so, and a fresh pull replaces it.
      if "$rodpull" resume "$dir" --threads 1 -q >"$dir.resume" 2>&1; then echo "rename $n: resumed a non-run"; exit 1; fi
      grep -q "not a run directory" "$dir.resume" || { echo "rename $n: unclear refusal"; cat "$dir.resume"; exit 1; }
      run_pull "$dir" >/dev/null 2>&1 && { echo "rename $n: pull into a half-made directory without --force"; exit 1; }
      "$rodpull" pull --bed "$work/bed/bed.h5" --out "$dir" --force --threads 1 -q "${small[@]}" "${pull[@]}" >/dev/null
      fresh=$((fresh + 1))
    elif grep -q '"status": "complete"' "$dir/run.json"; then
      # Killed after the last write: complete; resume says there is nothing to do.
      if "$rodpull" resume "$dir" --threads 1 -q >"$dir.resume" 2>&1; then echo "rename $n: resumed a complete run"; exit 1; fi
      grep -q "nothing to resume" "$dir.resume" || { echo "rename $n: unclear refusal"; cat "$dir.resume"; exit 1; }
    else
      "$rodpull" resume "$dir" --threads 1 -q >"$dir.resume" 2>&1 || { echo "rename $n (after=$after): resume failed"; cat "$dir.resume"; exit 1; }
      resumed=$((resumed + 1))
    fi
    compare "$dir"
    rm -rf "$dir" "$dir".replaced-*
  done
done
echo "kill at rename: ok ($resumed resumed, $fresh started afresh, ${#points[@]} renames x 2)"
