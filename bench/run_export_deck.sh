#!/usr/bin/env bash
# What the deck of `rodpull export-lammps` costs in LAMMPS over a bare withdrawal deck, on the same
# bed, side by side (issue 30: "with its default outputs at most 10 % over the minimal deck").
#
#   bench/run_export_deck.sh [small|full] [steps] [repeats]     (defaults: small 20000 5)
#
# In each repeat, at each rank count (NPS, default "1 2"), interleaved:
#  - minimal:  bench/cases/in.pull_bench (the paper's minimal pull deck) at the export's skin;
#  - standard: `export-lammps --bed` of the paper's withdrawal (5 d at 1e-3 sqrt(g d), 5.05e7
#              steps), run for STEPS steps with -var steps: every per-step cost of the long run, its
#              few frames (20 field frames, output.dump_frames particle frames per withdrawal) at
#              the ends only;
#  - full:     the same with --diagnostics full (a field frame every measure.field_every steps,
#              the rod zone updated every step).
# Throughput is particles x steps / LAMMPS's "Loop time". Writes a Markdown table (medians and
# the ratio to the minimal deck at the same rank count, repeat by repeat) to $OUT (default
# bench/results/export_deck_<bed>.md) and prints it.
# Environment: RODPULL (default <build>/rodpull), RODPULL_SHARED, RODPULL_BUILD_DIR, NPS.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$ROOT/bench/lammps_run.sh"
BUILD=${RODPULL_BUILD_DIR:-$ROOT/build}
SHARED=${RODPULL_SHARED:-$BUILD/reference}
RODPULL=${RODPULL:-$BUILD/rodpull}
NPS=${NPS:-1 2}
bed=${1:-small}; steps=${2:-20000}; reps=${3:-5}
OUT=${OUT:-$ROOT/bench/results/export_deck_${bed}.md}
case $bed in
  small) dc=20; sets=() ;;
  full) dc=51; sets=(--set container.diameter_m=0.051 --set container.fill_height_m=0.09 --set rod.depth_m=0.035) ;;
  *) echo "run_export_deck: bed must be small or full" >&2; exit 1 ;;
esac
data=$SHARED/peer/lammps/${bed}_settled.data
[[ -f $data ]] || { echo "run_export_deck: missing $data (set RODPULL_SHARED)" >&2; exit 1; }
command -v lmp >/dev/null || { echo "run_export_deck: lmp missing: run scripts/install-deps.sh" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/export_deck.XXXXXX")
trap 'rm -rf "$work"' EXIT

# The paper's withdrawal: 5 d at 1e-3 sqrt(g d), the scenario's own time step and skin.
paper=(--set withdrawal.travel_m=5e-3 --set withdrawal.speed_m_s=9.899494937e-05 "${sets[@]}")
for kind in standard full; do
  "$RODPULL" -q export-lammps --bed "$data" --out "$work/$kind" --diagnostics "$kind" "${paper[@]}" >/dev/null
done
skin_m=$(awk '/^neighbor/{print $2}' "$work/standard/in.rodpull")
skin_d=$(awk -v s="$skin_m" 'BEGIN{printf "%.6g", s / 1e-3}')
runs=$work/runs.txt
for rep in $(seq 1 "$reps"); do
  for np in $NPS; do
    lammps_command "$data" "$dc" "$steps" "$np" "$skin_d" "$work/fw_min.dat" "$work/min_${np}_$rep.log"
    (cd "$work" && "${LAMMPS_CMD[@]}" >/dev/null)
    echo "minimal $np $rep $(lammps_rate "$work/min_${np}_$rep.log")" >>"$runs"
    for kind in standard full; do
      rm -f "$work/$kind"/*.dump "$work/$kind"/rodforce*.txt
      cmd=(lmp -in in.rodpull -var steps "$steps" -log "log_${np}_$rep.lammps" -screen none)
      [[ $np -gt 1 ]] && cmd=(mpirun --allow-run-as-root --bind-to core -np "$np" "${cmd[@]}")
      (cd "$work/$kind" && "${cmd[@]}" >/dev/null)
      echo "$kind $np $rep $(lammps_rate "$work/$kind/log_${np}_$rep.lammps")" >>"$runs"
    done
    echo "[$(date +%T)] repeat $rep, $np rank(s): $(tail -3 "$runs" | awk '{printf "%s %.3g  ", $1, $4}')" >&2
  done
done
commit=$(git -C "$ROOT" describe --always --dirty --abbrev=7 2>/dev/null || echo unknown)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
particles=$(awk '/atoms$/{print $1; exit}' "$data")
/usr/bin/python3 - "$runs" "$bed" "$particles" "$steps" "$reps" "$commit" "$cpu" "$skin_d" >"$OUT" <<'PY'
import sys, statistics, datetime
runs, bed, particles, steps, reps, commit, cpu, skin = sys.argv[1:]
rate = {}
for line in open(runs):
    kind, np, rep, r = line.split()
    rate[(kind, int(np), int(rep))] = float(r)
print(f"## export-lammps deck against the minimal withdrawal deck, {bed} bed ({int(particles):,} particles, "
      f"{int(steps):,} steps, {reps} repeats)\n")
print(f"{datetime.date.today()}, {cpu}, rodpull commit {commit}; LAMMPS `lmp`, skin {skin} d in all three decks; "
      "`bench/run_export_deck.sh " + f"{bed} {steps} {reps}`. Cost = minimal rate / deck rate - 1, of each repeat "
      "(the three decks of a repeat run back to back), then the median.\n")
print("| ranks | minimal [M p-steps/s] | standard [M p-steps/s] | full [M p-steps/s] | standard's cost | full's cost |")
print("|---|---|---|---|---|---|")
for np in sorted({k[1] for k in rate}):
    reps_ = sorted({k[2] for k in rate if k[1] == np})
    med = {k: statistics.median(rate[(k, np, r)] for r in reps_) for k in ("minimal", "standard", "full")}
    cost = {k: statistics.median(rate[("minimal", np, r)] / rate[(k, np, r)] - 1 for r in reps_)
            for k in ("standard", "full")}
    print(f"| {np} | {med['minimal']/1e6:.2f} | {med['standard']/1e6:.2f} | {med['full']/1e6:.2f} | "
          f"{100*cost['standard']:+.1f} % | {100*cost['full']:+.1f} % |")
PY
cat "$OUT"
