#!/usr/bin/env bash
# Two builds of rodpull_pull_bench on the same bed, run alone and interleaved (A, B, A, B, ...),
# so that a drift of the host's speed hits both alike; prints each repeat's B/A, their median and
# geometric mean. For engine changes smaller than the machine's noise (issue 7).
#
#   bench/run_ab_solo.sh [small|full] STEPS REPEATS THREADS BIN_A BIN_B
#
# Environment: RODPULL_SHARED as in run_pull_bench.sh; SKIN_D (default 0.02, rodpull's withdrawal
# default); XA and XB, extra arguments for A and B (e.g. XB="--pair-sums-from 0").
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${RODPULL_SHARED:-${RODPULL_BUILD_DIR:-$ROOT/build}/reference}
SKIN_D=${SKIN_D:-0.02}
[[ $# == 6 ]] || { echo "usage: run_ab_solo.sh [small|full] STEPS REPEATS THREADS BIN_A BIN_B" >&2; exit 2; }
bed=$1; steps=$2; reps=$3; threads=$4; bin_a=$5; bin_b=$6
case $bed in
  small) diameter=20 ;;
  full) diameter=51 ;;
  *) echo "run_ab_solo: bed '$bed' is not one of small, full" >&2; exit 2 ;;
esac
for v in steps reps threads; do
  [[ ${!v} =~ ^[1-9][0-9]*$ ]] || { echo "run_ab_solo: $v '${!v}' must be a positive integer" >&2; exit 2; }
done
for b in "$bin_a" "$bin_b"; do [[ -x $b ]] || { echo "run_ab_solo: '$b' is not an executable" >&2; exit 2; }; done
data=$SHARED/peer/lammps/${bed}_settled.data
[[ -f $data ]] || { echo "run_ab_solo: missing $data (set RODPULL_SHARED)" >&2; exit 1; }
cores=$(seq -s, 0 $((threads - 1)))
run() {
  # shellcheck disable=SC2086  # $2: extra arguments, split on purpose
  OMP_NUM_THREADS=$threads taskset -c "$cores" "$1" --data "$data" --container-diameter "$diameter" \
    --steps "$steps" --threads "$threads" --skin "$SKIN_D" $2 | awk '/^particle_steps_per_s/{print $2}'
}
ratios=()
for r in $(seq 1 "$reps"); do
  a=$(run "$bin_a" "${XA:-}"); b=$(run "$bin_b" "${XB:-}")
  ratio=$(awk -v a="$a" -v b="$b" 'BEGIN{print b / a}')
  echo "repeat $r: A $a, B $b, B/A $ratio"
  ratios+=("$ratio")
done
printf '%s\n' "${ratios[@]}" | sort -g | awk '{x[NR] = $1; l += log($1)}
  END{m = NR % 2 ? x[(NR + 1) / 2] : (x[NR / 2] + x[NR / 2 + 1]) / 2
      printf "B/A median %.3f, geometric mean %.3f (%d repeats)\n", m, exp(l / NR), NR}'
