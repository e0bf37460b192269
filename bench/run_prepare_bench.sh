#!/usr/bin/env bash
# Preparation at a target packing fraction, calibration included (issue 30, target 1): for each
# target, `rodpull prepare --set preparation.target_phi_core=T` with a fresh calibration cache,
# the wall time of each phase from its preparation.json, and the phi_core of the bed actually
# prepared against the target (tolerance +-0.003).
#
#   bench/run_prepare_bench.sh [default|paper] [TARGET ...]   (defaults: default 0.59 0.60 0.61 0.62 0.63)
#
# default: the embedded default scenario (20 mm container, ~4,400 grains); paper:
# examples/paper.toml (51 mm, ~50,000 grains; 10-40 min a target here).
# Environment: RODPULL (default <build>/rodpull), RODPULL_BUILD_DIR, THREADS (default 2), OUT
# (default bench/results/prepare_<bed>.md; never overwritten; the table of the targets done so far
# is rewritten to OUT.partial after each target, so a long paper-bed round keeps what it measured
# if it is stopped), SET (extra "--set KEY=VALUE"
# arguments, e.g. a smaller container for a quick check).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${RODPULL_BUILD_DIR:-$ROOT/build}
RODPULL=${RODPULL:-$BUILD/rodpull}
THREADS=${THREADS:-2}
bed=${1:-default}
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(0.59 0.60 0.61 0.62 0.63)
case $bed in
  default) scenario=() ;;
  paper) scenario=("$ROOT/examples/paper.toml") ;;
  *) echo "run_prepare_bench: bed must be default or paper, not '$bed'" >&2; exit 1 ;;
esac
OUT=${OUT:-$ROOT/bench/results/prepare_$bed.md}
[[ -e $OUT ]] && { echo "run_prepare_bench: $OUT exists; move it first" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/prepare_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
read -r -a extra <<<"${SET:-}"
commit=$(git -C "$ROOT" describe --always --dirty --abbrev=7 2>/dev/null || echo unknown)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
mkdir -p "$(dirname "$OUT")"
given="$*"
table() {
  /usr/bin/python3 - "$work" "$bed" "$commit" "$cpu" "$THREADS" "$given" >"$OUT.partial" <<'PY'
import json, sys, datetime, pathlib
work, bed, commit, cpu, threads, args = sys.argv[1:]
work = pathlib.Path(work)
print(f"## Preparation at a target phi_core, {bed} bed, calibration included\n")
print(f"{datetime.date.today()}, {cpu}, {threads} threads, rodpull commit {commit}, a fresh calibration cache "
      f"for each target; `bench/run_prepare_bench.sh {bed} {args}`.\n")
print("Calibration: the small calibration beds; beds: every bed of the scenario's own size that the "
      "correction prepared (the kept one included); then the phases of the kept bed.\n")
print("| target | phi_core | within 0.003 | exit | grains | knob | calibration beds | beds | "
      "calibration [s] | beds [s] | kept bed: sedimentation [s] | taps [s] | relaxation [s] | final [s] | wall [s] |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for line in open(work / "runs.txt"):
    t, rc, wall = line.split()
    p = work / f"bed_{t}" / "preparation.json"
    if not p.exists():
        print(f"| {t} | - | no | {rc} | | | | | | | | | | | {float(wall):.0f} |")
        continue
    d = json.loads(p.read_text())
    c, ph = d.get("calibration", {}), d.get("phase_wall_s", {})
    ok = abs(d["phi_core"] - float(t)) <= 0.003
    print(f"| {t} | {d['phi_core']:.4f} | {'yes' if ok else 'no'} | {rc} | {d['grains_kept']:,} | "
          f"{c.get('knob', '-')} | {c.get('calibration_beds_prepared', 0)} | {len(c.get('bed_attempts', []))} | "
          f"{c.get('calibration_wall_s', 0):.0f} | {c.get('bed_attempts_wall_s', 0):.0f} | "
          f"{ph.get('sedimentation', 0):.0f} | {ph.get('taps', 0):.0f} | "
          f"{ph.get('relaxation', 0):.0f} | {ph.get('final_steps', 0):.0f} | {float(wall):.0f} |")
PY
}
for t in "${targets[@]}"; do
  mkdir -p "$work/cache_$t"
  t0=$(date +%s.%N)
  rc=0
  RODPULL_CACHE_DIR=$work/cache_$t "$RODPULL" -q prepare "${scenario[@]}" --out "$work/bed_$t" --threads "$THREADS" \
    --set preparation.target_phi_core="$t" "${extra[@]}" >"$work/log_$t" 2>&1 || rc=$?
  echo "$t $rc $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b - a}')" >>"$work/runs.txt"
  echo "[$(date +%T)] target $t: exit $rc, $(tail -1 "$work/runs.txt" | cut -d' ' -f3) s" >&2
  table
done
mv "$OUT.partial" "$OUT"
cat "$OUT"
