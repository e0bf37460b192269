#!/usr/bin/env bash
# The paper-scale study, one piece at a time (docs/validation.md, "Paper reproduction").
#
#   validation/paper_scale.sh PIECE [PIECE ...]   # run (or continue) these pieces
#   validation/paper_scale.sh --list              # the pieces of validation/paper_scale.tsv
#
# A piece is one line of validation/paper_scale.tsv: a bed prepared at the paper's geometry
# (examples/paper.toml; the container diameter may differ) at a target phi_core, then one
# withdrawal from it at the piece's speed, travel and time step. Pieces whose beds are the same
# (target, grain diameter, seed, container) share one bed, prepared by the first of them, in
# $RUNS/beds/. Each piece fits in
# about 2 hours on 2 cores (measured times in docs/validation.md) and is resumable: run the same
# command again after an interruption. The bed is prepared again from the start if its
# preparation was interrupted (the calibration cache makes the second search go straight to the
# setting found before); an interrupted withdrawal continues from its last checkpoint
# (`rodpull resume`, byte-identical to an uninterrupted run).
#
# The run directories (beds, dumps, checkpoints: large) go to $RUNS (default runs/validation),
# which git ignores. The small results that the figures are made from are copied to
# $RESULTS/PIECE (default validation/results/paper_scale): result.json, preparation.json,
# run.json of both steps, a thinned timeseries, the R_jam tables and the exact commands with
# their wall times (commands.txt). validation/paper_scale_report.py draws the figures and the
# claim-by-claim table from those copies.
#
# Environment: RODPULL (default build/rodpull), THREADS (default 2), RUNS, RESULTS, TABLE (another
# table of pieces, same columns), and SET:
# extra "--set KEY=VALUE" arguments given to both steps (the regression test shrinks the bed
# with it; a piece run with SET is not a piece of the study).
set -euo pipefail
cd "$(dirname "$0")/.."
table=${TABLE:-validation/paper_scale.tsv}
rodpull=${RODPULL:-build/rodpull}
threads=${THREADS:-2}
runs=${RUNS:-runs/validation}
results=${RESULTS:-validation/results/paper_scale}
extra=${SET:-}
py=/usr/bin/python3

pieces() { grep -v '^#' "$table" | awk 'NF >= 6 {print $1}'; }

if [[ $# -eq 0 ]]; then
  echo "usage: $0 PIECE [PIECE ...] | --list" >&2
  exit 1
fi
if [[ $1 == --list ]]; then
  pieces
  exit 0
fi

# One command, logged with its wall time to the piece's commands.txt (the results' provenance).
logged() {
  local log=$1
  shift
  local t0
  t0=$(date +%s)
  echo "\$ $*" >>"$log"
  "$@"
  echo "# wall time $(($(date +%s) - t0)) s, finished $(date -u +%Y-%m-%dT%H:%M:%SZ)" >>"$log"
}

for piece in "$@"; do
  line=$(grep -v '^#' "$table" | awk -v p="$piece" '$1 == p')
  if [[ -z $line ]]; then
    echo "paper_scale: no piece '$piece' in $table (pieces: $(pieces | tr '\n' ' '))" >&2
    exit 1
  fi
  read -r _ phi dg seed factor travel container dt_factor prep <<<"$line"
  container=${container:-0.051}
  dt_factor=${dt_factor:-1}
  speed=$(awk -v f="$factor" 'BEGIN {printf "%.10g", f * 9.899494937e-05}')
  # The paper's time step 1e-4 sqrt(d/g), d = 1 mm, g = 9.8 m/s^2.
  dt=$(awk -v f="$dt_factor" 'BEGIN {printf "%.17g", f * 1.0101525445522107e-06}')
  dir=$runs/$piece
  out=$results/$piece
  mkdir -p "$dir" "$out"
  log=$out/commands.txt
  # The bed: prepared at the target phi_core (the target search), or with the preparation keys of
  # the prep column as given (a protocol the search does not steer, e.g. the preparation gas).
  if [[ -n ${prep:-} && $prep != - ]]; then
    knob=()
    IFS=, read -ra kv <<<"$prep"
    for k in "${kv[@]}"; do knob+=(--set "$k"); done
    tag=_$(tr -d '=' <<<"${prep//preparation./}" | tr ',' '_')
  else
    knob=(--set "preparation.target_phi_core=$phi")
    tag=
  fi
  # shellcheck disable=SC2206
  common=("${knob[@]}" --set "grains.diameter_m=$dg" --set "simulation.seed=$seed"
          --set "container.diameter_m=$container" $extra)
  bed=$runs/beds/phi${phi}_dg${dg}_s${seed}_c${container}${tag}
  [[ -f $dir/bed/bed.h5 ]] && bed=$dir/bed  # the first piece's bed, prepared before beds were shared
  if [[ ! -f $bed/bed.h5 ]]; then
    rm -rf "$bed"  # an interrupted preparation: prepared again from the start
    mkdir -p "$(dirname "$bed")"
    logged "$log" "$rodpull" prepare examples/paper.toml --out "$bed" --threads "$threads" "${common[@]}"
  elif [[ ! -d $dir/pull ]]; then
    echo "# bed: $bed (shared; its preparation is logged with the piece that made it)" >>"$log"
  fi
  if [[ ! -f $dir/pull/result.json ]]; then
    if [[ -d $dir/pull ]]; then
      logged "$log" "$rodpull" resume "$dir/pull" --threads "$threads"
    else
      # The bed's own resolved scenario (with the preparation setting its target search kept).
      # A longer withdrawal step scales the preparation's step too (preparation.time_step_factor
      # multiplies it), past its stability limit: the bed is made already, so the factor is
      # divided by dt_factor to keep the scenario's preparation step the one the bed was made with.
      prep_factor=$(awk -F= '/^time_step_factor/ {gsub(/ /, "", $2); print $2}' "$bed/scenario.toml")
      prep_factor=$(awk -v a="${prep_factor:-5}" -v f="$dt_factor" 'BEGIN {x = a / f; printf "%.10g", (x < 1 ? 1 : x)}')
      # shellcheck disable=SC2086
      logged "$log" "$rodpull" pull --bed "$bed/bed.h5" "$bed/scenario.toml" --out "$dir/pull" \
        --threads "$threads" $extra --set "withdrawal.speed_m_s=$speed" --set "withdrawal.travel_m=$travel" \
        --set "simulation.time_step_s=$dt" --set "preparation.time_step_factor=$prep_factor"
    fi
  fi
  cp "$bed/preparation.json" "$out/preparation.json"
  cp "$bed/run.json" "$out/prepare_run.json"
  cp "$dir/pull/result.json" "$out/result.json"
  cp "$dir/pull/run.json" "$out/pull_run.json"
  cp "$dir/pull/scenario.toml" "$out/scenario.toml"
  "$py" validation/extract_fields.py "$dir/pull" "$out"
  echo "paper_scale: $piece done -> $out"
done
