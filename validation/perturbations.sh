#!/usr/bin/env bash
# The perturbation studies on the default bed (docs/perturbations.md): the container shaken at
# 50 Hz, Gamma 0 to 2 (examples/sweep-vibration.toml), and air blown through the bed, U/U_mf 0 to
# 0.9 (examples/sweep-gas.toml). Each is one sweep of 4 pulls from one shared bed, ~15-25 min on
# 2 cores; rerun the same command to continue an interrupted one.
#
#   validation/perturbations.sh [vibration] [gas]      # default: both
#   validation/perturbations.sh paper                  # the paper-scale pieces (below)
#
# `paper`: the pieces of validation/paper_scale_perturbed.tsv, run by validation/paper_scale.sh
# from the shortcut study's reference bed (its results to validation/results/perturbations/
# paper_scale/PIECE), each with its perturbation: ~15-20 min each on 2 cores.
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
declare -A paper_set=(
  [shaken_g0.5_f50_phi0.620]="--set vibration.frequency_hz=50 --set vibration.gamma=0.5"
  [shaken_g1.0_f50_phi0.620]="--set vibration.frequency_hz=50 --set vibration.gamma=1.0"
  [gas_u0.5_phi0.620]="--set gas.superficial_velocity_m_s=0.397528 --set gas.porosity=0.381"
  [shaken_g0.25_f50_phi0.620]="--set vibration.frequency_hz=50 --set vibration.gamma=0.25"
  [shaken_g0.5_f100_phi0.620]="--set vibration.frequency_hz=100 --set vibration.gamma=0.5"
)
for study in "${studies[@]}"; do
  case $study in
    vibration | gas) ;;
    paper)
      for piece in shaken_g0.5_f50_phi0.620 shaken_g1.0_f50_phi0.620 gas_u0.5_phi0.620 shaken_g0.25_f50_phi0.620 \
        shaken_g0.5_f100_phi0.620; do
        RODPULL=$rodpull TABLE=validation/paper_scale_perturbed.tsv SET="${paper_set[$piece]}" \
          RESULTS=validation/results/perturbations/paper_scale validation/paper_scale.sh "$piece"
      done
      continue
      ;;
    *) echo "perturbations: unknown study '$study' (vibration, gas, paper)" >&2; exit 1 ;;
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
