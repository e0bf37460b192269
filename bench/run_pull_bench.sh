#!/usr/bin/env bash
# Withdrawal-phase benchmark, rodpull vs LAMMPS side by side on the same settled bed.
#
#   bench/run_pull_bench.sh [small|full|default] [steps] [repeats]     (defaults: small 50000 3)
#
# Beds: the shared small and full beds (data/reference), or the default scenario's bed, prepared
# here (`rodpull prepare`, 2 threads) and written as a LAMMPS data file (`export-lammps`), so that
# all three engines below start from the same positions without contact history.
# Runs, interleaved in each repeat: the bare engine with 1 and 2 threads (rodpull_pull_bench) at
# each skin of RODPULL_SKIN_D; the user's command, `rodpull pull --bed DATA` with its default
# outputs (timeseries rows, field frames, particle and contact frames, checkpoints) at each skin
# of CLI_SKIN_D, with 1 and 2 threads; then LAMMPS (bench/cases/in.pull_bench) with 1 and 2 MPI
# ranks (`mpirun --bind-to core`) at each skin of LAMMPS_SKIN_D. Throughput is particles x steps /
# time of the stepping loop (LAMMPS: "Loop time"; `rodpull pull`: its withdrawal loop, outputs
# included, and apart from them its steps alone, from run.json's withdrawal_phases_s). Writes a
# Markdown table with best and median of the repeats and the ratio rodpull/LAMMPS at equal core
# count, at equal skin and against LAMMPS's first skin; the cost of the user's command over the
# bare engine, output by output; and the parallel efficiency of each engine (also repeat by
# repeat), to $OUT (default bench/results/pull_<bed>.md) and prints it.
# Environment: RODPULL_SHARED (default <build>/reference: data/reference unpacked by the build),
# RODPULL_BUILD_DIR (default <repo>/build), NPS (thread/rank counts, default "1 2"),
# LAMMPS_SKIN_D (LAMMPS's neighbour skins in grain diameters, default "0.1 0.02": the paper
# deck's and rodpull's), RODPULL_SKIN_D (the bare engine's, default "0.1 0.02") and CLI_SKIN_D
# (`rodpull pull`'s, default 0.02, its simulation.skin_m; empty: no user-command runs). The
# first skin of RODPULL_SKIN_D is the one checked against the LAMMPS record. The skin changes no
# result (the list holds every contact either way), only the number of listed pairs and the
# rebuilds. The grain diameter d of the skins is the decks' length unit, 1 mm.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
source "$ROOT/bench/lammps_run.sh"
SHARED=${RODPULL_SHARED:-${RODPULL_BUILD_DIR:-$ROOT/build}/reference}
BUILD=${RODPULL_BUILD_DIR:-$ROOT/build}
bed=${1:-small}; steps=${2:-50000}; reps=${3:-3}
NPS=${NPS:-"1 2"}
RODPULL_SKIN_D=${RODPULL_SKIN_D:-"0.1 0.02"}
LAMMPS_SKIN_D=${LAMMPS_SKIN_D:-"0.1 0.02"}
CLI_SKIN_D=${CLI_SKIN_D-0.02}
OUT=${OUT:-$ROOT/bench/results/pull_${bed}.md}
[[ $steps =~ ^[1-9][0-9]*$ ]] || { echo "run_pull_bench: steps '$steps' must be a positive integer" >&2; exit 2; }
[[ $reps =~ ^[1-9][0-9]*$ ]] || { echo "run_pull_bench: repeats '$reps' must be a positive integer" >&2; exit 2; }
bench=$BUILD/rodpull_pull_bench
rodpull=$BUILD/rodpull
[[ -x $bench ]] || { echo "run_pull_bench: build rodpull_pull_bench first ($bench)" >&2; exit 1; }
[[ -x $rodpull ]] || { echo "run_pull_bench: build rodpull first ($rodpull)" >&2; exit 1; }
command -v lmp >/dev/null || { echo "run_pull_bench: lmp missing: run scripts/install-deps.sh" >&2; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/pull_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
# The scenario of the user's command: the bench's pull speed (1e-3 sqrt(g d), d = 1 mm) and
# steps, and each bed's geometry (the default scenario's is the small bed's).
dt=1.0101525445522107e-06
vp=9.899494936611666e-05
cli_set=(--set "withdrawal.speed_m_s=$vp"
         --set "withdrawal.travel_m=$(awk -v n="$steps" -v dt="$dt" -v v="$vp" 'BEGIN {printf "%.17g", n * dt * v}')")
# Particle and contact frames are a fixed number per run (output.dump_frames, 20, plus the first),
# not per step: at the bench's few 10,000 steps 21 frames would weigh ~15 times what they weigh in
# a default run (20 frames over its 300,000 steps). The user's command therefore writes its frames
# at a default run's rate, CLI_FRAMES_PER_STEP (20 / 300,000); every other output at its default
# interval. The table gives the frames' cost, per frame, on its own.
CLI_FRAMES_PER_STEP=${CLI_FRAMES_PER_STEP:-6.6666666666666667e-05}
cli_set+=(--set "output.dump_frames=$(awk -v n="$steps" -v r="$CLI_FRAMES_PER_STEP" 'BEGIN {f = int(n * r + 0.5); print f < 1 ? 1 : f}')")
# A run shorter than 6 timeseries rows (600 steps; a smoke test's) is refused by the scenario
# check: it gets rows more often than the default's 100 steps.
(( steps < 600 )) && cli_set+=(--set "output.sample_every=$(( steps >= 6 ? steps / 6 : 1 ))")
case $bed in
  small) dc=20; data=$SHARED/peer/lammps/small_settled.data ;;
  full) dc=51; data=$SHARED/peer/lammps/full_settled.data
    cli_set+=(--set container.diameter_m=0.051 --set container.fill_height_m=0.09 --set rod.depth_m=0.035) ;;
  default) dc=20; data=$work/default_bed/bed.data
    "$rodpull" -q prepare --out "$work/default_prep" --threads 2 >&2
    "$rodpull" -q export-lammps "$work/default_prep/bed.h5" --out "$work/default_bed" >/dev/null ;;
  *) echo "run_pull_bench: bed '$bed'; allowed: small, full, default" >&2; exit 2 ;;
esac
[[ -f $data ]] || { echo "run_pull_bench: missing $data (set RODPULL_SHARED)" >&2; exit 1; }

first_skin=${RODPULL_SKIN_D%% *}
runs=$work/runs.txt       # lines: engine@skin cores rep particle_steps_per_s Fw_end rss_kib rebuilds
phases=$work/phases.txt   # lines: skin cores rep particles steps loop_s steps_s rows_s fields_s frames_s checkpoints_s frames
ref=
[[ $bed == small ]] && ref=$SHARED/peer/lammps/rodforce_small_np1_data.dat
[[ $bed == full ]] && ref=$SHARED/peer/lammps/rodforce_full_np2_data.dat

# In each repeat rodpull's thread counts follow each other at each skin, then LAMMPS's rank
# counts: the parallel efficiency is then a ratio of runs made back to back, which the host's slow
# spells (minutes here) hit alike, rather than of runs a LAMMPS run apart.
for rep in $(seq 1 "$reps"); do
  for skin in $RODPULL_SKIN_D; do
    for np in $NPS; do
      extra=()
      [[ $rep == 1 && $np == 1 && $skin == "$first_skin" && -n $ref && -f $ref ]] && extra=(--reference "$ref")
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
  for skin in $CLI_SKIN_D; do
    for np in $NPS; do
      dir=$work/cli_${np}_${rep}_$skin
      "$rodpull" -q pull --bed "$data" --out "$dir" --threads "$np" "${cli_set[@]}" \
        --set "simulation.skin_m=$(awk -v s="$skin" 'BEGIN {printf "%.17g", s * 1e-3}')" > "$work/cli.log"
      /usr/bin/python3 - "$dir" "$skin" "$np" "$rep" "$runs" "$phases" <<'PY'
import json, sys
d, skin, np, rep, runs, phases = sys.argv[1:]
r = json.load(open(d + "/run.json"))
p = r["withdrawal_phases_s"]
frames = sum(1 for line in open(d + "/dumps/withdrawal.dump") if line.startswith("ITEM: TIMESTEP"))
with open(runs, "a") as f:
    print(f"pull@{skin} {np} {rep} {r['particle_steps_per_s']:.6e} - {r['peak_rss_bytes'] // 1024} {r['neighbor_rebuilds']}", file=f)
with open(phases, "a") as f:
    print(skin, np, rep, r["particles"], r["steps"], r["withdrawal_wall_s"], p["steps"], p["timeseries row"],
          p["field frame"], p["dump frame"], p["checkpoint"], frames, file=f)
PY
      rm -rf "$dir"
      echo "[$(date +%T)] rodpull pull $np thread(s), skin $skin d, repeat $rep: $(tail -1 "$runs" | cut -d' ' -f4) particle-steps/s" >&2
    done
  done
  for skin in $LAMMPS_SKIN_D; do
    for np in $NPS; do
      log=$work/lmp_${np}_${rep}_$skin.log
      lammps_command "$data" "$dc" "$steps" "$np" "$skin" "$work/fw_lammps_$np.dat" "$log"
      # Peak RSS: of the one process at 1 rank (for mpirun, of the launcher only: not reported).
      (cd "$work" && /usr/bin/time -f "%M" -o "$work/rss_lmp_${np}_${rep}.txt" "${LAMMPS_CMD[@]}")
      rss=$(tail -1 "$work/rss_lmp_${np}_${rep}.txt"); [[ $np -gt 1 ]] && rss=-
      fw=$(awk '/^BENCH: Fw_end/{f=$3} END{print f}' "$log")
      echo "lammps@$skin $np $rep $(lammps_rate "$log") $fw $rss -" >> "$runs"
      echo "[$(date +%T)] LAMMPS   $np rank(s), skin $skin d, repeat $rep: $(tail -1 "$runs" | cut -d' ' -f4) particle-steps/s" >&2
    done
  done
done

mkdir -p "$(dirname "$OUT")"
commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')
particles=$(awk '/^particles/{print $2}' "$work/rp_1_1_$first_skin.txt")
touch "$phases"
/usr/bin/python3 - "$runs" "$phases" "$bed" "$particles" "$steps" "$reps" "$commit" "$cpu" "$(nproc)" "$first_skin" \
  "$LAMMPS_SKIN_D" > "$OUT" <<'PY'
import sys, statistics, datetime
runs, phases, bed, particles, steps, reps, commit, cpu, ncpu, first_skin, lskins = sys.argv[1:]
lskins = lskins.split()
med = statistics.median
data, fw, rss, rebuilds, byrep = {}, {}, {}, {}, {}
for line in open(runs):
    eng, np, rep, rate, f, kib, nreb = line.split()
    data.setdefault((eng, int(np)), []).append(float(rate))
    byrep[(eng, int(np), int(rep))] = float(rate)
    fw[(eng, int(np))] = f
    if kib != "-":
        rss.setdefault(eng, []).append(int(kib))
    if nreb != "-" and int(np) == 1:
        rebuilds[eng] = nreb
engines = sorted({e for e, _ in data})
skin_of = lambda e: e.split("@")[1]
bare = sorted((e for e in engines if e.startswith("rodpull@")), key=lambda e: skin_of(e) != first_skin)
cli = [e for e in engines if e.startswith("pull@")]
lammps = [e for e in engines if e.startswith("lammps@")]
label = lambda e: ("bare engine" if e.startswith("rodpull@") else "`rodpull pull`" if e.startswith("pull@") else "LAMMPS")
nps = sorted({k[1] for k in data})
print(f"## Withdrawal phase, {bed} bed ({int(particles):,} particles, {int(steps):,} steps, {reps} repeats)\n")
print(f"{datetime.date.today()}, {cpu} ({ncpu} CPUs), rodpull commit {commit} (rebuilds at 1 thread: "
      + ", ".join(f"{label(e)} at {skin_of(e)} d: {rebuilds.get(e, '?')}" for e in bare + cli)
      + "), LAMMPS `lmp` (gran/hertz/history, newton off, skin " + " and ".join(f"{s} d" for s in lskins)
      + "), no contact history at start. `rodpull pull` is the user's command with its default outputs "
      "(its withdrawal loop, outputs included).\n")
print("| cores | rodpull | skin | best | median | LAMMPS skin | LAMMPS best | LAMMPS median | ratio best | ratio median | Fw end rodpull / LAMMPS [ρgd³] |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for np in nps:
    for e in bare + cli:
        r = data.get((e, np))
        if not r: continue
        s = skin_of(e)
        # At equal skin first, then against LAMMPS's first skin (the paper deck's).
        for ls in [x for x in lskins if x == s] + [x for x in lskins[:1] if x != s]:
            l = data.get(("lammps@" + ls, np))
            if not l: continue
            f = (f"{float(fw[(e, np)]):.4f} / {float(fw[('lammps@' + ls, np)]):.4f}" if e in bare else "–")
            eq = " (equal)" if ls == s else ""
            print(f"| {np} | {label(e)} | {s} d | {max(r)/1e6:.2f} M | {med(r)/1e6:.2f} M | {ls} d{eq} | "
                  f"{max(l)/1e6:.2f} M | {med(l)/1e6:.2f} M | {max(r)/max(l):.2f} | {med(r)/med(l):.2f} | {f} |")
# The user's command against the bare engine at the same skin and threads, repeat by repeat
# (the two run one after the other), and its outputs' shares of its steps' time.
ph = [line.split() for line in open(phases)]
if ph:
    print("\nThe user's command against the bare engine (same skin, threads and repeat; medians over the repeats): "
          "the loop with every default output, its steps alone, the outputs that recur with the run's length "
          "(timeseries rows, field frames, checkpoints) as a share of the steps' time, and the particle and "
          "contact frames: a fixed number per run (output.dump_frames + the first), written here at a default "
          "run's rate (20 frames over its 300,000 steps), and their cost per frame:\n")
    print("| cores | skin | bare engine | `rodpull pull` loop | its steps | loop / bare | steps / bare | rows + field frames + checkpoints | particle frames: count, s each | their share of the loop |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for np in nps:
        for s in sorted({p[0] for p in ph}):
            rows = [p for p in ph if p[0] == s and int(p[1]) == np]
            if not rows: continue
            loop, stp, bar, rec, fr, nfr, share = [], [], [], [], [], [], []
            for p in rows:
                n, k = int(p[3]), int(p[4])
                loop_s, steps_s, rows_s, fields_s, frames_s, ckpt_s = map(float, p[5:11])
                b = byrep.get(("rodpull@" + s, np, int(p[2])))
                if b is None: continue
                loop.append(n * k / loop_s); stp.append(n * k / steps_s); bar.append(b)
                rec.append((rows_s + fields_s + ckpt_s) / steps_s)
                fr.append(frames_s / int(p[11])); nfr.append(int(p[11])); share.append(frames_s / loop_s)
            if not loop: continue
            print(f"| {np} | {s} d | {med(bar)/1e6:.2f} M | {med(loop)/1e6:.2f} M | {med(stp)/1e6:.2f} M | "
                  f"{med([a / b for a, b in zip(loop, bar)]):.3f} | {med([a / b for a, b in zip(stp, bar)]):.3f} | "
                  f"{100 * med(rec):.1f} % | {med(nfr):.0f} × {med(fr):.3f} s | {100 * med(share):.1f} % |")
# Parallel efficiency from the fewest to the most cores: of the best repeats, of the medians, and
# repeat by repeat (runs of one repeat are made back to back: the paired figure is the one the
# host's slow spells distort least).
if len(nps) > 1:
    lo, hi = nps[0], nps[-1]
    print(f"\nParallel efficiency, {lo} → {hi} cores (throughput at {hi} / ({hi / lo:g} × at {lo})):\n")
    print("| engine | skin | best repeats | medians | repeat by repeat: median | range |")
    print("|---|---|---|---|---|---|")
    for eng in bare + cli + lammps:
        a, b = data.get((eng, lo)), data.get((eng, hi))
        if not a or not b: continue
        scale = hi / lo
        paired = [byrep[(eng, hi, r)] / (scale * byrep[(eng, lo, r)]) for r in range(1, int(reps) + 1)
                  if (eng, hi, r) in byrep and (eng, lo, r) in byrep]
        print(f"| {label(eng)} | {skin_of(eng)} d | {100*max(b)/(scale*max(a)):.0f} % | {100*med(b)/(scale*med(a)):.0f} % | "
              f"{100*med(paired):.0f} % | {100*min(paired):.0f}–{100*max(paired):.0f} % |")
lref = "lammps@" + lskins[0]
if "rodpull@" + first_skin in rss and lref in rss:
    r, l = min(rss["rodpull@" + first_skin]), min(rss[lref])
    n = int(particles)
    print(f"\nPeak RSS, 1 thread / 1 rank (smallest of the repeats): rodpull (bare engine, skin {first_skin} d) {r/1024:.1f} MiB "
          f"({r*1024/n:.0f} B/particle), LAMMPS (skin {lskins[0]} d) {l/1024:.1f} MiB ({l*1024/n:.0f} B/particle); "
          f"ratio rodpull/LAMMPS {r/l:.2f}. Both include the executable and its libraries."
          + (f" `rodpull pull`: {min(rss[cli[0]])/1024:.1f} MiB." if cli and cli[0] in rss else ""))
print("\nParticle-steps/s; all repeats:\n")
for k in sorted(data):
    print(f"- {k[0]} {k[1]}: " + ", ".join(f"{v/1e6:.2f} M" for v in data[k]))
PY
if [[ -f $work/reference_check.txt ]]; then
  { echo; echo "Fw record of rodpull (1 thread, skin $first_skin d) vs \`$(basename "$ref")\` (LAMMPS, data-file start):"; echo
    grep -E '^(reference_lines_compared|Fw_max|Fxy_max)' "$work/reference_check.txt" | sed 's/^/- /'; } >> "$OUT"
fi
cat "$OUT"
