# Sourced by the benchmark scripts: one LAMMPS withdrawal run of bench/cases/in.pull_bench, the
# same command everywhere (the deck's variables, `mpirun --bind-to core` from 2 ranks).
#
#   lammps_command DATA DC STEPS RANKS SKIN_D REC LOG   # sets the array LAMMPS_CMD
#   lammps_rate LOG                                     # particle-steps/s of its loop
lammps_command() {
  local data=$1 dc=$2 steps=$3 ranks=$4 skin=$5 rec=$6 log=$7
  LAMMPS_CMD=(lmp -in "$ROOT/bench/cases/in.pull_bench" -var data "$data" -var Dc "$dc"
              -var nsteps "$steps" -var skin "$skin" -var rec "$rec" -log "$log" -screen none)
  if [[ $ranks -gt 1 ]]; then
    LAMMPS_CMD=(mpirun --allow-run-as-root --bind-to core -np "$ranks" "${LAMMPS_CMD[@]}")
  fi
}

lammps_rate() {
  awk '/^Loop time/{t=$4; n=$(NF-1); s=$9} END{printf "%.6e", n*s/t}' "$1"
}
