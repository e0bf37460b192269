#!/usr/bin/env bash
# Where rodpull's withdrawal step spends its time (issue 7: "report what limits you, with a
# profile"): samples rodpull_pull_bench with perf's cpu-clock event (a timer, so it works in VMs
# without hardware counters) and sums the samples by phase of the step.
#
#   bench/run_profile.sh [small|full] [steps] [threads]     (defaults: small 20000 1)
#
# Writes a Markdown table to $OUT (default bench/results/profile_<bed>_<threads>t.md) and prints
# it. Needs `perf` (Debian: linux-perf) and perf_event_paranoid <= 2 (the default allows a user
# to profile their own processes). Environment: RODPULL_SHARED, RODPULL_BUILD_DIR as in
# run_pull_bench.sh; SKIN_D, rodpull's skin in grain diameters (default 0.02, its withdrawal default).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${RODPULL_SHARED:-${RODPULL_BUILD_DIR:-$ROOT/build}/reference}
BUILD=${RODPULL_BUILD_DIR:-$ROOT/build}
bed=${1:-small}; steps=${2:-20000}; threads=${3:-1}
case $bed in
  small) diameter=20 ;;
  full) diameter=51 ;;
  *) echo "run_profile: bed '$bed' is not one of small, full" >&2; exit 2 ;;
esac
[[ $steps =~ ^[1-9][0-9]*$ ]] || { echo "run_profile: steps '$steps' must be a positive integer" >&2; exit 2; }
[[ $threads =~ ^[1-9][0-9]*$ ]] || { echo "run_profile: threads '$threads' must be a positive integer" >&2; exit 2; }
command -v perf > /dev/null || { echo "run_profile: perf not found (apt-get install linux-perf)" >&2; exit 1; }
bench=$BUILD/rodpull_pull_bench
data=$SHARED/peer/lammps/${bed}_settled.data
[[ -x $bench ]] || { echo "run_profile: build rodpull_pull_bench first ($bench)" >&2; exit 1; }
[[ -f $data ]] || { echo "run_profile: missing $data (set RODPULL_SHARED)" >&2; exit 1; }
OUT=${OUT:-$ROOT/bench/results/profile_${bed}_${threads}t.md}
SKIN_D=${SKIN_D:-0.02}  # rodpull's withdrawal default [d]

work=$(mktemp -d "${TMPDIR:-/tmp}/profile.XXXXXX")
trap 'rm -rf "$work"' EXIT
perf record -q -e cpu-clock -F 2000 -o "$work/perf.data" -- env OMP_NUM_THREADS="$threads" "$bench" \
  --data "$data" --container-diameter "$diameter" --steps "$steps" --threads "$threads" --skin "$SKIN_D" \
  > "$work/out.txt"
perf report -i "$work/perf.data" --no-children --sort dso,symbol --stdio 2> /dev/null > "$work/report.txt"

commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
mkdir -p "$(dirname "$OUT")"
/usr/bin/python3 - "$work/report.txt" "$work/out.txt" "$bed" "$steps" "$threads" "$commit" "$SKIN_D" > "$OUT" <<'PY'
import re, sys, datetime
report, out, bed, steps, threads, commit, skin = sys.argv[1:]
info = dict(l.split(None, 1) for l in open(out) if " " in l.strip())
# Phase of each symbol. The first half of the step (half-kick, drift, packing the rows) is its own
# function (drift_avx512 or drift_scalar of engine/particle_passes, called by drift_range from
# the region of FusedForces::evaluate); the per-particle pass is a lambda of FusedForces::evaluate,
# or finish_avx512 and finish_scalar where the pair pass formed the sums (those sums, sum_rows,
# are counted with the pair pass), which in a step that nobody observes also do the next step's
# half-kick and drift (FinishPass::ahead), so that drift_avx512 is left with the steps that store
# or rebuild; what is left in FusedForces::evaluate's own symbol is mostly the threads spinning at
# the region's barriers (SpinBarrier, inlined there). Before 1d2e28b the region was
# Simulation::compute_forces; both names are matched, so older engines profile alike.
phases = [
    ("pair pass: contact law", r"pairs_avx512|pairs_portable"),
    ("pair pass: the pair sums (AVX-512 rows)", r"sum_rows|sum_block_rows"),
    ("pair pass: staging the rows (loads, transposes)", r"stage_lanes|stage_pair"),
    ("wall pass (contacts of the wall candidates)", r"walls_any"),
    ("per-particle pass (pair sums, wall results, gravity, 2nd half-kick; in a step nobody "
     "observes, the next step's half-kick and drift too, the halos' included)",
     r"(FusedForces::evaluate|Simulation::compute_forces)\(.*\)::\{lambda|finish_avx512|finish_scalar|drift_apart|"
     r"drift_particles_apart"),
    ("the region outside the passes (waits at its spin barriers, one in a step whose rows are ready, two otherwise; rod total)",
     r"FusedForces::evaluate|Simulation::compute_forces"),
    ("kick-drift pass (1st half-kick, drift, rod placement, row packing)",
     r"drift_range|drift_avx512|drift_scalar"),
    ("step() outside the passes (thread rebalancing, the rod placed anew after a change of its "
     "motion, the rows copied back before a rebuild)", r"Simulation::step|Simulation::evaluate|place_rod_after_carry|settle_rows"),
    ("neighbour list build and spatial sort", r"NeighborList|permute|spatial_order"),
    ("OpenMP runtime (region starts and ends)", r"libgomp|GOMP_|gomp_"),
    ("kernel", r"\[k\]|kernel"),
]
share = {name: 0.0 for name, _ in phases}
other = 0.0
top = []
for line in open(report):
    m = re.match(r"\s*([0-9.]+)%\s+(.*)$", line)
    if not m:
        continue
    pct = float(m.group(1))
    # "<dso> [.] <symbol>  -  -": the dso names the OpenMP runtime, whose symbols are stripped.
    sym = re.sub(r"(\s+-)+\s*$", "", re.sub(r"\s+", " ", m.group(2).strip()))
    top.append((pct, sym))
    for name, pat in phases:
        if re.search(pat, sym):
            share[name] += pct
            break
    else:
        other += pct
print(f"## Profile of the withdrawal step, {bed} bed, {threads} thread(s)\n")
print(f"{datetime.date.today()}, rodpull commit {commit}; `perf record -e cpu-clock -F 2000` on "
      f"`rodpull_pull_bench` ({steps} steps, {info.get('particles', '?').strip()} particles, "
      f"skin {skin} d, {info.get('pairs', '?').strip()} listed pairs, {info.get('contacts', '?').strip()} in contact; "
      f"{float(info.get('particle_steps_per_s', 'nan')):.3g} particle-steps/s in this run). "
      "Shares of all samples, reading the bed and setup included.\n")
print("| phase | share of samples |")
print("|---|---|")
for name, _ in phases:
    print(f"| {name} | {share[name]:.1f} % |")
print(f"| other (reading the data file, setup, libc) | {other:.1f} % |")
print("\nTop symbols:\n")
for pct, sym in top[:8]:
    print(f"- {pct:.2f} % {sym}")
PY
cat "$OUT"
