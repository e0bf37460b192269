#!/usr/bin/env bash
# Paired A/B of two rodpull_pull_bench binaries at 1 thread, for changes smaller than this VM's
# noise (identical runs differ by up to 45 % over minutes).
#
#   bench/run_ab_pair.sh [small|full] STEPS REPEATS BIN_A BIN_B
#
# Each repeat runs A on core 0 and B on core 1 at the same time, then the other way round. The
# host's drift hits both alike, and the product of the two ratios B/A cancels the difference
# between the cores (they ran up to 30 % apart here, either one the slower). Prints each repeat and the
# geometric mean of B/A. XA and XB add arguments to A's and B's command (e.g. XB="--skin 0.02").
# Environment: RODPULL_SHARED (default <build>/reference: data/reference unpacked by the build).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${RODPULL_SHARED:-${RODPULL_BUILD_DIR:-$ROOT/build}/reference}
[[ $# -eq 5 ]] || { echo "usage: run_ab_pair.sh [small|full] STEPS REPEATS BIN_A BIN_B" >&2; exit 2; }
bed=$1; steps=$2; reps=$3; A=$4; B=$5
case $bed in
  small) dc=20 ;;
  full) dc=51 ;;
  *) echo "run_ab_pair: bed '$bed' is not one of small, full" >&2; exit 2 ;;
esac
[[ $steps =~ ^[1-9][0-9]*$ ]] || { echo "run_ab_pair: STEPS '$steps' must be a positive integer" >&2; exit 2; }
[[ $reps =~ ^[1-9][0-9]*$ ]] || { echo "run_ab_pair: REPEATS '$reps' must be a positive integer" >&2; exit 2; }
[[ $(nproc) -ge 2 ]] || { echo "run_ab_pair: needs 2 cores" >&2; exit 1; }
for bin in "$A" "$B"; do [[ -x $bin ]] || { echo "run_ab_pair: '$bin' is not an executable" >&2; exit 1; }; done
data=$SHARED/peer/lammps/${bed}_settled.data
[[ -f $data ]] || { echo "run_ab_pair: missing $data (set RODPULL_SHARED)" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/ab_pair.XXXXXX")
trap 'rm -rf "$work"' EXIT
args=(--data "$data" --container-diameter "$dc" --steps "$steps" --threads 1)
read -r -a xa <<< "${XA:-}"; read -r -a xb <<< "${XB:-}"
rate() { awk '/^particle_steps_per_s/{print $2}' "$1"; }
for rep in $(seq 1 "$reps"); do
  taskset -c 0 "$A" "${args[@]}" "${xa[@]}" > "$work/a0" & taskset -c 1 "$B" "${args[@]}" "${xb[@]}" > "$work/b1"; wait
  taskset -c 1 "$A" "${args[@]}" "${xa[@]}" > "$work/a1" & taskset -c 0 "$B" "${args[@]}" "${xb[@]}" > "$work/b0"; wait
  echo "$(rate "$work/a0") $(rate "$work/a1") $(rate "$work/b0") $(rate "$work/b1")"
done | /usr/bin/python3 -c '
import math, sys
logs = []
for line in sys.stdin:
    a0, a1, b0, b1 = map(float, line.split())
    r = math.sqrt((b1 / a0) * (b0 / a1))  # same moment, other core; both pairings
    logs.append(math.log(r))
    print(f"A {a0/1e6:.2f} M (core 0) {a1/1e6:.2f} M (core 1)   B {b0/1e6:.2f} M (core 0) {b1/1e6:.2f} M (core 1)   B/A {r:.3f}")
print(f"B/A geometric mean {math.exp(sum(logs) / len(logs)):.3f} over {len(logs)} repeats")
'
