#!/usr/bin/env bash
# The perturbation studies on the default bed (docs/perturbations.md): the container shaken at
# 50 Hz, Gamma 0 to 2 (examples/sweep-vibration.toml), and air blown through the bed, U/U_mf 0 to
# 0.9 (examples/sweep-gas.toml). Each is one sweep of 4 pulls from one shared bed, ~15-25 min on
# 2 cores; rerun the same command to continue an interrupted one.
#
#   validation/perturbations.sh [vibration] [gas]      # default: both
#
# The sweeps (beds, runs) go to $RUNS (default runs/validation/perturbations, git-ignored). The
# small results go to validation/results/perturbations/STUDY: summary.csv, the figure, and the
# exact commands with their wall times (commands.txt).
# Environment: RODPULL (default build/rodpull), JOBS (default 2: pulls at once, 1 thread each).
set -euo pipefail
cd "$(dirname "$0")/.."
rodpull=${RODPULL:-build/rodpull}
runs=${RUNS:-runs/validation/perturbations}
jobs=${JOBS:-2}
studies=("$@")
[[ ${#studies[@]} -gt 0 ]] || studies=(vibration gas)
for study in "${studies[@]}"; do
  case $study in
    vibration | gas) ;;
    *) echo "perturbations: unknown study '$study' (vibration, gas)" >&2; exit 1 ;;
  esac
  out=validation/results/perturbations/$study
  mkdir -p "$out" "$runs"
  log=$out/commands.txt
  t0=$(date +%s)
  cmd=("$rodpull" sweep "examples/sweep-$study.toml" --out "$runs/$study" --jobs "$jobs")
  echo "\$ ${cmd[*]}" >>"$log"
  "${cmd[@]}"
  echo "# wall time $(($(date +%s) - t0)) s, finished $(date -u +%Y-%m-%dT%H:%M:%SZ), $("$rodpull" --version)" >>"$log"
  /usr/bin/python3 python/report_sweep.py "$runs/$study" "$runs/$study/report" >/dev/null
  cp "$runs/$study/summary.csv" "$out/summary.csv"
  cp "$runs/$study/report/fig_$study.png" "$out/fig_$study.png"
  echo "perturbations: $study -> $out"
done
