#!/usr/bin/env bash
# Cost scaling of rodpull's withdrawal step with the number of particles (issue 7).
#
#   bench/run_scaling_bench.sh [copies...]       (default: 1 10 100)
#
# The shared small bed (4,348 particles: grains and rod spheres) is stacked COPIES times
# (bench/tools/stack_bed.py: the settled bed in every copy, each above the first on its own
# frozen floor grains; same composition and contacts per particle, a longer rod), and each
# stack is pulled for about PS particle-steps (default 2e8; at least 100 steps) with THREADS
# threads (default 1), REPS repeats (default 3), at skin SKIN_D grain diameters (default 0.02,
# rodpull's withdrawal default), the sizes taking turns. Writes a Markdown table of time per
# particle-step (best and median of the repeats) and peak RSS per particle to $OUT (default
# bench/results/scaling.md). With LAMMPS=1 each run of rodpull is followed by LAMMPS on the same
# stack and steps (bench/cases/in.pull_bench, skin LAMMPS_SKIN_D, default 0.1 d; THREADS ranks,
# `mpirun --bind-to core` from 2), and the table gets its cost beside rodpull's.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$ROOT/bench/lammps_run.sh"
SHARED=${RODPULL_SHARED:-${RODPULL_BUILD_DIR:-$ROOT/build}/reference}
BUILD=${RODPULL_BUILD_DIR:-$ROOT/build}
PS=${PS:-2e8}; THREADS=${THREADS:-1}; REPS=${REPS:-3}; SKIN_D=${SKIN_D:-0.02}
LAMMPS=${LAMMPS:-0}; LAMMPS_SKIN_D=${LAMMPS_SKIN_D:-0.1}
[[ $LAMMPS == 0 || $LAMMPS == 1 ]] || { echo "run_scaling_bench: LAMMPS is '$LAMMPS'; allowed: 0 or 1" >&2; exit 2; }
[[ $LAMMPS == 0 ]] || command -v lmp >/dev/null || { echo "run_scaling_bench: lmp missing: run scripts/install-deps.sh" >&2; exit 1; }
OUT=${OUT:-$ROOT/bench/results/scaling.md}
copies=("$@"); [[ ${#copies[@]} -gt 0 ]] || copies=(1 10 100)
bench=$BUILD/rodpull_pull_bench
src=$SHARED/peer/lammps/small_settled.data
[[ -f $src ]] || { echo "run_scaling_bench: missing $src (set RODPULL_SHARED)" >&2; exit 1; }
[[ -x $bench ]] || { echo "run_scaling_bench: build rodpull_pull_bench first ($bench)" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/scaling_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
runs=$work/runs.txt
for c in "${copies[@]}"; do
  /usr/bin/python3 "$ROOT/bench/tools/stack_bed.py" "$src" "$c" "$work/bed_$c.data"
done
# The sizes take turns (1, 10, 100, 1, 10, 100, ...), so that a slow or a fast spell of the host,
# which lasts minutes here, falls on all of them alike instead of on one size's repeats.
for rep in $(seq 1 "$REPS"); do
  for c in "${copies[@]}"; do
    n=$(awk '/ atoms$/{print $1; exit}' "$work/bed_$c.data")
    steps=$(/usr/bin/python3 -c "print(max(100, int(float('$PS') / $n)))")
    /usr/bin/time -f "%M" -o "$work/rss.txt" env OMP_NUM_THREADS="$THREADS" "$bench" --data "$work/bed_$c.data" \
      --container-diameter 20 --steps "$steps" --threads "$THREADS" --skin "$SKIN_D" > "$work/out.txt"
    awk -v c="$c" -v rss="$(tail -1 "$work/rss.txt")" '/^particles/{n=$2} /^steps/{s=$2}
      /^particle_steps_per_s/{r=$2} /^rebuilds/{b=$2} /^pairs/{p=$2} /^contacts/{k=$2}
      END{print c, n, s, r, b, p, rss, k}' "$work/out.txt" >> "$runs"
    echo "[$(date +%T)] $c copies, $n particles, $steps steps, repeat $rep: $(tail -1 "$runs" | cut -d' ' -f4) particle-steps/s" >&2
    if [[ $LAMMPS == 1 ]]; then
      lammps_command "$work/bed_$c.data" 20 "$steps" "$THREADS" "$LAMMPS_SKIN_D" "$work/fw_lammps.dat" "$work/lmp.log"
      (cd "$work" && "${LAMMPS_CMD[@]}")
      echo "$c $(lammps_rate "$work/lmp.log")" >> "$work/lammps.txt"
      echo "[$(date +%T)] $c copies, LAMMPS $THREADS rank(s), repeat $rep: $(tail -1 "$work/lammps.txt" | cut -d' ' -f2) particle-steps/s" >&2
    fi
  done
done
mkdir -p "$(dirname "$OUT")"
commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
[[ -f $work/lammps.txt ]] || : > "$work/lammps.txt"
/usr/bin/python3 - "$runs" "$THREADS" "$commit" "$SKIN_D" "$work/lammps.txt" "$LAMMPS_SKIN_D" > "$OUT" <<'PY'
import sys, datetime, statistics
runs, threads, commit, skin, lammps_runs, lammps_skin = sys.argv[1:]
best, rates = {}, {}
for line in open(runs):
    c, n, s, r, b, p, rss, k = line.split()
    key = int(c)
    rates.setdefault(key, []).append(float(r))
    rec = best.get(key)
    if rec is None or float(r) > rec["rate"]:
        best[key] = {"n": int(n), "steps": int(s), "rate": float(r), "rebuilds": b, "pairs": int(p),
                     "contacts": int(k),
                     "rss": int(rss) if rec is None else min(rec["rss"], int(rss))}
    else:
        rec["rss"] = min(rec["rss"], int(rss))
print(f"## Cost scaling, stacked small beds, {threads} thread(s)\n")
print(f"{datetime.date.today()}, rodpull commit {commit}, skin {skin} d; {len(rates[min(rates)])} repeats "
      "of each size, the sizes taking turns; particle-steps/s of the best repeat, ns per particle-step of the "
      "best and of the median one\n")
print("| copies | particles | steps | pairs/particle | pairs in contact | particle-steps/s | ns per particle-step, best | vs smallest | ns, median | vs smallest | rebuilds | peak RSS | bytes/particle |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
base = base_median = None
for c in sorted(best):
    b = best[c]
    ns = 1e9 / b["rate"]
    ns_median = 1e9 / statistics.median(rates[c])
    base = base or ns
    base_median = base_median or ns_median
    print(f"| {c} | {b['n']:,} | {b['steps']:,} | {b['pairs']/b['n']:.2f} | {100*b['contacts']/b['pairs']:.0f} % | "
          f"{b['rate']/1e6:.2f} M | {ns:.1f} | {ns/base:.2f} | {ns_median:.1f} | {ns_median/base_median:.2f} | "
          f"{b['rebuilds']} | {b['rss']/1024:.0f} MiB | {b['rss']*1024/b['n']:.0f} |")
lammps = {}
for line in open(lammps_runs):
    c, r = line.split()
    lammps.setdefault(int(c), []).append(float(r))
if lammps:
    print(f"\nLAMMPS (`lmp`, {threads} rank(s), skin {lammps_skin} d) on the same stacks and steps, each run right "
          "after rodpull's; ratio = rodpull's particle-steps/s over LAMMPS's (best over best, median over median)\n")
    print("| copies | particles | LAMMPS ns per particle-step, best | vs smallest | ns, median | vs smallest | ratio best | ratio median |")
    print("|---|---|---|---|---|---|---|---|")
    base = base_median = None
    for c in sorted(lammps):
        ns = 1e9 / max(lammps[c])
        ns_median = 1e9 / statistics.median(lammps[c])
        base = base or ns
        base_median = base_median or ns_median
        print(f"| {c} | {best[c]['n']:,} | {ns:.1f} | {ns/base:.2f} | {ns_median:.1f} | {ns_median/base_median:.2f} | "
              f"{best[c]['rate']/max(lammps[c]):.2f} | {statistics.median(rates[c])/statistics.median(lammps[c]):.2f} |")
PY
cat "$OUT"
