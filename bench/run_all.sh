#!/usr/bin/env bash
# Every table and profile behind bench/README.md's Results, in one command (issue 7):
#
#   bench/run_all.sh            # ~60 min on the 2-core VM; writes into $RESULTS
#
# In order: the side-by-side withdrawal tables of the small, the full and the default scenario's
# bed (run_pull_bench.sh: the bare engine, the user's `rodpull pull` and LAMMPS at both skins),
# the cost scaling on 1 and 2 threads (run_scaling_bench.sh), the same beside LAMMPS's on 1 and 2
# cores (run_scaling_bench.sh with LAMMPS=1: fewer particle-steps and repeats, LAMMPS being the
# slow part), the profiles of both beds on 1 and 2 threads (run_profile.sh), and the cost of the
# export-lammps deck over the minimal deck on the small bed (run_export_deck.sh), and the
# preparation at the five targets 0.59-0.63 with fresh calibration caches (run_prepare_bench.sh):
# the default bed (~7 min) and, with PREPARE_PAPER=1, the paper's bed (1-3 h more). $RESULTS
# (default bench/results) must hold none of the files it writes: move last round's tables first (we keep them under bench/results/<engine commit>/), so
# that no result on disk is overwritten. The settings are those of the published round; each can
# be changed: SMALL_STEPS (20000), SMALL_REPS (8), FULL_STEPS (10000), FULL_REPS (5),
# DEFAULT_STEPS (20000), DEFAULT_REPS (5),
# SCALING_REPS (5), COPIES ("1 2 10 30 100 127"), LAMMPS_SCALING (1; 0: none),
# LAMMPS_SCALING_PS (1e8 particle-steps a run), LAMMPS_SCALING_REPS (3), PROFILE_SMALL_STEPS
# (20000), PROFILE_FULL_STEPS (3000); BEDS ("small full default"; the profiles are of small and
# full), PROFILES (1; 0: none, where perf is
# missing); EXPORT_DECK (1; 0: none), EXPORT_STEPS (20000), EXPORT_REPS (5); PREPARE (1; 0: none),
# PREPARE_PAPER (0; 1: the paper's bed too), PREPARE_TARGETS ("0.59 0.60 0.61 0.62 0.63"), PREPARE_SET
# (extra --set arguments of the preparation bench; the smoke test shrinks the bed with it).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
RESULTS=${RESULTS:-$ROOT/bench/results}
SMALL_STEPS=${SMALL_STEPS:-20000}; SMALL_REPS=${SMALL_REPS:-8}
FULL_STEPS=${FULL_STEPS:-10000}; FULL_REPS=${FULL_REPS:-5}
DEFAULT_STEPS=${DEFAULT_STEPS:-20000}; DEFAULT_REPS=${DEFAULT_REPS:-5}
SCALING_REPS=${SCALING_REPS:-5}; COPIES=${COPIES:-"1 2 10 30 100 127"}
LAMMPS_SCALING=${LAMMPS_SCALING:-1}; LAMMPS_SCALING_PS=${LAMMPS_SCALING_PS:-1e8}
LAMMPS_SCALING_REPS=${LAMMPS_SCALING_REPS:-3}
PROFILE_SMALL_STEPS=${PROFILE_SMALL_STEPS:-20000}; PROFILE_FULL_STEPS=${PROFILE_FULL_STEPS:-3000}
BEDS=${BEDS:-"small full default"}; PROFILES=${PROFILES:-1}
EXPORT_DECK=${EXPORT_DECK:-1}; EXPORT_STEPS=${EXPORT_STEPS:-20000}; EXPORT_REPS=${EXPORT_REPS:-5}
PREPARE=${PREPARE:-1}; PREPARE_PAPER=${PREPARE_PAPER:-0}
PREPARE_TARGETS=${PREPARE_TARGETS:-"0.59 0.60 0.61 0.62 0.63"}; PREPARE_SET=${PREPARE_SET:-}

read -r -a beds <<< "$BEDS"
read -r -a copies <<< "$COPIES"
read -r -a prepare_targets <<< "$PREPARE_TARGETS"
for bed in "${beds[@]}"; do
  [[ $bed == small || $bed == full || $bed == default ]] ||
    { echo "run_all: BEDS holds '$bed'; allowed: small, full, default" >&2; exit 2; }
done
[[ $PROFILES == 0 || $PROFILES == 1 ]] || { echo "run_all: PROFILES is '$PROFILES'; allowed: 0 or 1" >&2; exit 2; }
[[ $EXPORT_DECK == 0 || $EXPORT_DECK == 1 ]] || { echo "run_all: EXPORT_DECK is '$EXPORT_DECK'; allowed: 0 or 1" >&2; exit 2; }
[[ $PREPARE == 0 || $PREPARE == 1 ]] || { echo "run_all: PREPARE is '$PREPARE'; allowed: 0 or 1" >&2; exit 2; }
[[ $PREPARE_PAPER == 0 || $PREPARE_PAPER == 1 ]] ||
  { echo "run_all: PREPARE_PAPER is '$PREPARE_PAPER'; allowed: 0 or 1" >&2; exit 2; }
[[ $LAMMPS_SCALING == 0 || $LAMMPS_SCALING == 1 ]] ||
  { echo "run_all: LAMMPS_SCALING is '$LAMMPS_SCALING'; allowed: 0 or 1" >&2; exit 2; }

targets=("$RESULTS/scaling.md" "$RESULTS/scaling_2t.md")
[[ $LAMMPS_SCALING == 1 ]] && targets+=("$RESULTS/scaling_lammps.md" "$RESULTS/scaling_lammps_2t.md")
[[ $EXPORT_DECK == 1 ]] && targets+=("$RESULTS/export_deck_small.md")
[[ $PREPARE == 1 ]] && targets+=("$RESULTS/prepare_default.md")
[[ $PREPARE_PAPER == 1 ]] && targets+=("$RESULTS/prepare_paper.md")
for bed in "${beds[@]}"; do
  targets+=("$RESULTS/pull_$bed.md")
  [[ $PROFILES == 1 && $bed != default ]] && targets+=("$RESULTS/profile_${bed}_1t.md" "$RESULTS/profile_${bed}_2t.md")
done
for f in "${targets[@]}"; do
  if [[ -e $f ]]; then
    echo "run_all: $f exists; move last round's results out of $RESULTS first (or set RESULTS)" >&2
    exit 1
  fi
done
mkdir -p "$RESULTS"

steps_of() { case $1 in small) echo "$SMALL_STEPS" ;; full) echo "$FULL_STEPS" ;; *) echo "$DEFAULT_STEPS" ;; esac; }
reps_of() { case $1 in small) echo "$SMALL_REPS" ;; full) echo "$FULL_REPS" ;; *) echo "$DEFAULT_REPS" ;; esac; }
profile_steps_of() { [[ $1 == small ]] && echo "$PROFILE_SMALL_STEPS" || echo "$PROFILE_FULL_STEPS"; }

for bed in "${beds[@]}"; do
  OUT=$RESULTS/pull_$bed.md "$ROOT/bench/run_pull_bench.sh" "$bed" "$(steps_of "$bed")" "$(reps_of "$bed")"
done
REPS=$SCALING_REPS THREADS=1 OUT=$RESULTS/scaling.md "$ROOT/bench/run_scaling_bench.sh" "${copies[@]}"
REPS=$SCALING_REPS THREADS=2 OUT=$RESULTS/scaling_2t.md "$ROOT/bench/run_scaling_bench.sh" "${copies[@]}"
if [[ $LAMMPS_SCALING == 1 ]]; then
  for threads in 1 2; do
    suffix=$([[ $threads == 1 ]] && echo "" || echo _2t)
    PS=$LAMMPS_SCALING_PS REPS=$LAMMPS_SCALING_REPS THREADS=$threads LAMMPS=1 OUT=$RESULTS/scaling_lammps$suffix.md \
      "$ROOT/bench/run_scaling_bench.sh" "${copies[@]}"
  done
fi
if [[ $PROFILES == 1 ]]; then
  for bed in "${beds[@]}"; do
    [[ $bed == default ]] && continue
    for threads in 1 2; do
      OUT=$RESULTS/profile_${bed}_${threads}t.md "$ROOT/bench/run_profile.sh" "$bed" "$(profile_steps_of "$bed")" "$threads"
    done
  done
fi
if [[ $EXPORT_DECK == 1 ]]; then
  OUT=$RESULTS/export_deck_small.md "$ROOT/bench/run_export_deck.sh" small "$EXPORT_STEPS" "$EXPORT_REPS"
fi
if [[ $PREPARE == 1 ]]; then
  SET=$PREPARE_SET OUT=$RESULTS/prepare_default.md "$ROOT/bench/run_prepare_bench.sh" default "${prepare_targets[@]}"
fi
if [[ $PREPARE_PAPER == 1 ]]; then
  SET=$PREPARE_SET OUT=$RESULTS/prepare_paper.md "$ROOT/bench/run_prepare_bench.sh" paper "${prepare_targets[@]}"
fi
echo "run_all: wrote ${targets[*]}"
