#!/usr/bin/env bash
# Withdrawal-phase benchmark, rodpull vs LAMMPS side by side on the same settled bed.
#
#   bench/run_pull_bench.sh [small|full] [steps] [repeats]     (defaults: small 50000 3)
#
# Runs, interleaved in each repeat: rodpull with 1 and 2 threads (rodpull_pull_bench), then LAMMPS
# with 1 and 2 MPI ranks (bench/cases/in.pull_bench, `mpirun --bind-to core`). Throughput is
# particles x steps / time of the stepping loop (LAMMPS: "Loop time"). Writes a Markdown table
# with best and median of the repeats and the ratio rodpull/LAMMPS at equal core count, and the
# parallel efficiency of each engine (also repeat by repeat), to $OUT (default
# bench/results/pull_<bed>.md) and prints it.
# Environment: RODPULL_SHARED (default <build>/reference: data/reference unpacked by the build), RODPULL_BUILD_DIR (default <repo>/build),
# NPS (thread/rank counts, default "1 2"), LAMMPS_SKIN_D (LAMMPS's neighbour skin in grain
# diameters, default 0.1, the paper deck's) and RODPULL_SKIN_D (rodpull's, default "0.1 0.02":
# the deck's and rodpull's withdrawal default, simulation.skin_m). With several skins rodpull runs
# at each in every repeat and the table has a row for each; the first is the one checked against
# the LAMMPS record. The skin changes no result (the list holds every contact either way), only
# the number of listed pairs and the rebuilds.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$ROOT/bench/lammps_run.sh"
SHARED=${RODPULL_SHARED:-${RODPULL_BUILD_DIR:-$ROOT/build}/reference}
BUILD=${RODPULL_BUILD_DIR:-$ROOT/build}
bed=${1:-small}; steps=${2:-50000}; reps=${3:-3}
NPS=${NPS:-"1 2"}
RODPULL_SKIN_D=${RODPULL_SKIN_D:-"0.1 0.02"}
LAMMPS_SKIN_D=${LAMMPS_SKIN_D:-0.1}
OUT=${OUT:-$ROOT/bench/results/pull_${bed}.md}
case $bed in
  small) dc=20 ;;
  full) dc=51 ;;
  *) echo "run_pull_bench: bed must be small or full" >&2; exit 1 ;;
esac
data=$SHARED/peer/lammps/${bed}_settled.data
bench=$BUILD/rodpull_pull_bench
[[ -f $data ]] || { echo "run_pull_bench: missing $data (set RODPULL_SHARED)" >&2; exit 1; }
[[ -x $bench ]] || { echo "run_pull_bench: build rodpull_pull_bench first ($bench)" >&2; exit 1; }
command -v lmp >/dev/null || { echo "run_pull_bench: lmp missing: run scripts/install-deps.sh" >&2; exit 1; }

first_skin=${RODPULL_SKIN_D%% *}
work=$(mktemp -d "${TMPDIR:-/tmp}/pull_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
runs=$work/runs.txt   # lines: engine cores rep particle_steps_per_s Fw_end
ref=$SHARED/peer/lammps/rodforce_${bed}_np1_data.dat
[[ $bed == full ]] && ref=$SHARED/peer/lammps/rodforce_full_np2_data.dat

# In each repeat rodpull's thread counts follow each other at each skin, then LAMMPS's rank
# counts: the parallel efficiency is then a ratio of runs made back to back, which the host's slow
# spells (minutes here) hit alike, rather than of runs a LAMMPS run apart.
for rep in $(seq 1 "$reps"); do
  for skin in $RODPULL_SKIN_D; do
    for np in $NPS; do
      extra=()
      [[ $rep == 1 && $np == 1 && $skin == "$first_skin" && -f $ref ]] && extra=(--reference "$ref")
      tag=${np}_${rep}_${skin}
      /usr/bin/time -f "%M" -o "$work/rss_rp_$tag.txt" \
        "$bench" --data "$data" --container-diameter "$dc" --steps "$steps" --threads "$np" \
        --skin "$skin" --record "$work/fw_rodpull_$np.dat" "${extra[@]}" > "$work/rp_$tag.txt"
      awk -v np="$np" -v rep="$rep" -v skin="$skin" -v rss="$(tail -1 "$work/rss_rp_$tag.txt")" \
        '/^particle_steps_per_s/{r=$2} /^Fw_end/{f=$2} /^rebuilds/{b=$2}
         END{print "rodpull@" skin, np, rep, r, f, rss, b}' "$work/rp_$tag.txt" >> "$runs"
      [[ ${#extra[@]} -gt 0 ]] && cp "$work/rp_$tag.txt" "$work/reference_check.txt"
      echo "[$(date +%T)] rodpull  $np thread(s), skin $skin d, repeat $rep: $(tail -1 "$runs" | cut -d' ' -f4) particle-steps/s" >&2
    done
  done

  for np in $NPS; do
    log=$work/lmp_${np}_${rep}.log
    lammps_command "$data" "$dc" "$steps" "$np" "$LAMMPS_SKIN_D" "$work/fw_lammps_$np.dat" "$log"
    # Peak RSS: of the one process at 1 rank (for mpirun, of the launcher only: not reported).
    (cd "$work" && /usr/bin/time -f "%M" -o "$work/rss_lmp_${np}_${rep}.txt" "${LAMMPS_CMD[@]}")
    rss=$(tail -1 "$work/rss_lmp_${np}_${rep}.txt"); [[ $np -gt 1 ]] && rss=-
    fw=$(awk '/^BENCH: Fw_end/{f=$3} END{print f}' "$log")
    echo "lammps $np $rep $(lammps_rate "$log") $fw $rss -" >> "$runs"
    echo "[$(date +%T)] LAMMPS   $np rank(s),   repeat $rep: $(tail -1 "$runs" | cut -d' ' -f4) particle-steps/s" >&2
  done
done

mkdir -p "$(dirname "$OUT")"
commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
particles=$(awk '/^particles/{print $2}' "$work/rp_1_1_$first_skin.txt")
python3 - "$runs" "$bed" "$particles" "$steps" "$reps" "$commit" "$cpu" "$(nproc)" "$first_skin" \
  "$LAMMPS_SKIN_D" > "$OUT" <<'PY'
import sys, statistics, datetime
runs, bed, particles, steps, reps, commit, cpu, ncpu, first_skin, lskin = sys.argv[1:]
data = {}
fw = {}
rss = {}
rebuilds = {}
for line in open(runs):
    eng, np, rep, rate, f, kib, nreb = line.split()
    data.setdefault((eng, int(np)), []).append(float(rate))
    fw[(eng, int(np))] = f
    if kib != "-":
        rss.setdefault(eng, []).append(int(kib))
    if nreb != "-" and int(np) == 1:
        rebuilds[eng] = nreb
skins = sorted({e.split("@")[1] for e, _ in data if e.startswith("rodpull@")}, key=lambda s: s != first_skin)
print(f"## Withdrawal phase, {bed} bed ({int(particles):,} particles, {int(steps):,} steps, {reps} repeats)\n")
print(f"{datetime.date.today()}, {cpu} ({ncpu} CPUs), rodpull commit {commit} (skin "
      + ", ".join(f"{s} d: {rebuilds.get('rodpull@' + s, '?')} rebuilds at 1 thread" for s in skins)
      + f"), LAMMPS `lmp` (gran/hertz/history, newton off, skin {lskin} d), no contact history at start\n")
print("| cores | rodpull skin | rodpull best | rodpull median | LAMMPS best | LAMMPS median | ratio best | ratio median | Fw end rodpull / LAMMPS [ρgd³] |")
print("|---|---|---|---|---|---|---|---|---|")
for np in sorted({k[1] for k in data}):
    for skin in skins:
        eng = "rodpull@" + skin
        r, l = data.get((eng, np)), data.get(("lammps", np))
        if not r or not l: continue
        rb, rm, lb, lm = max(r), statistics.median(r), max(l), statistics.median(l)
        print(f"| {np} | {skin} d | {rb/1e6:.2f} M | {rm/1e6:.2f} M | {lb/1e6:.2f} M | {lm/1e6:.2f} M | "
              f"{rb/lb:.2f} | {rm/lm:.2f} | {float(fw[(eng, np)]):.4f} / {float(fw[('lammps', np)]):.4f} |")
# Parallel efficiency from the fewest to the most cores: of the best repeats, of the medians, and
# repeat by repeat (runs of one repeat are made back to back: the paired figure is the one the
# host's slow spells distort least).
byrep = {}
for line in open(runs):
    eng, np, rep, rate = line.split()[:4]
    byrep[(eng, int(np), int(rep))] = float(rate)
nps = sorted({k[1] for k in data})
if len(nps) > 1:
    lo, hi = nps[0], nps[-1]
    print(f"\nParallel efficiency, {lo} → {hi} cores (throughput at {hi} / ({hi / lo:g} × at {lo})):\n")
    print("| engine | best repeats | medians | repeat by repeat: median | range |")
    print("|---|---|---|---|---|")
    for eng in ["rodpull@" + s for s in skins] + ["lammps"]:
        a, b = data.get((eng, lo)), data.get((eng, hi))
        if not a or not b: continue
        scale = hi / lo
        paired = [byrep[(eng, hi, r)] / (scale * byrep[(eng, lo, r)]) for r in range(1, int(reps) + 1)
                  if (eng, hi, r) in byrep and (eng, lo, r) in byrep]
        name = f"rodpull, skin {eng.split('@')[1]} d" if eng.startswith("rodpull@") else "LAMMPS"
        print(f"| {name} | {100*max(b)/(scale*max(a)):.0f} % | {100*statistics.median(b)/(scale*statistics.median(a)):.0f} % | "
              f"{100*statistics.median(paired):.0f} % | {100*min(paired):.0f}–{100*max(paired):.0f} % |")
if "rodpull@" + first_skin in rss and "lammps" in rss:
    r, l = min(rss["rodpull@" + first_skin]), min(rss["lammps"])
    n = int(particles)
    print(f"\nPeak RSS, 1 thread / 1 rank (smallest of the repeats): rodpull (skin {first_skin} d) {r/1024:.1f} MiB "
          f"({r*1024/n:.0f} B/particle), LAMMPS {l/1024:.1f} MiB ({l*1024/n:.0f} B/particle); "
          f"ratio rodpull/LAMMPS {r/l:.2f}. Both include the executable and its libraries.")
print("\nParticle-steps/s; all repeats:\n")
for k in sorted(data):
    print(f"- {k[0]} {k[1]}: " + ", ".join(f"{v/1e6:.2f} M" for v in data[k]))
PY
if [[ -f $work/reference_check.txt ]]; then
  { echo; echo "Fw record of rodpull (1 thread, skin $first_skin d) vs \`$(basename "$ref")\` (LAMMPS, data-file start):"; echo
    grep -E '^(reference_lines_compared|Fw_max|Fxy_max)' "$work/reference_check.txt" | sed 's/^/- /'; } >> "$OUT"
fi
cat "$OUT"
