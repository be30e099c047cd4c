#!/usr/bin/env bash
# Runs the default scenarios of the examples (shortened) with two demmat binaries and compares
# every output file but run.json and resume.toml byte for byte: the check that a refactoring
# keeps the bits. Usage: scripts/same_outputs.sh REFERENCE_DEMMAT NEW_DEMMAT [WORKDIR]
# (WORKDIR defaults to a fresh temporary directory). Exit 0 when every file is the same.
set -euo pipefail
ref=$(readlink -f "$1"); new=$(readlink -f "$2")
work=${3:-$(mktemp -d)}
cd "$(dirname "$0")/.."
ex=$PWD/examples
mpirun_cmd=(mpirun --allow-run-as-root --oversubscribe -np 2)
keel=(--set stages.settle.duration=0.3 --set stages.settle.min_duration=0.05 --set stages.stiffen.duration=0.01
      --set stages.relax.duration=0.01 --set stages.relax.min_duration=0.005 --set stages.penetrate.duration=0.05)
cases=(
  "keel_t1|$ex/keel.toml|--threads 1 ${keel[*]}"
  "keel_t2|$ex/keel.toml|--threads 2 ${keel[*]}"
  "box_fig6b|$ex/box_fig6b.toml|--set simulation.duration=1.0"
  "table1_test2_particle|$ex/table1_test2_particle.toml|"
  "elasticity_fig7|$ex/elasticity_fig7.toml|"
  "drum|$ex/rotating_drum.toml|--set stages.settle.duration=0.05 --set stages.spin.duration=0.05"
  "silo|$ex/silo_pour.toml|--set stages.fill.duration=0.1 --set stages.discharge.duration=0.05"
  "rolling_pile|$ex/rolling_pile.toml|--set stages.pour.duration=0.05 --set stages.settle.duration=0.02"
  "cohesive_pile|$ex/cohesive_pile.toml|--set stages.pour.duration=0.05 --set stages.settle.duration=0.02"
)
status=0
run_case() {  # binary, outdir, scenario, args, mpi?
  local bin=$1 out=$2 scen=$3 args=$4 mpi=$5
  if [[ $mpi == 1 ]]; then "${mpirun_cmd[@]}" "$bin" run -q "$scen" -o "$out" $args >"$out.log" 2>&1
  else "$bin" run -q "$scen" -o "$out" $args >"$out.log" 2>&1; fi
}
compare() {
  local name=$1
  local diffs
  diffs=$(diff -rq -x run.json -x resume.toml -x '*.log' "$work/ref/$name" "$work/new/$name" || true)
  if [[ -n $diffs ]]; then echo "DIFFER $name:"; echo "$diffs" | head -20; status=1
  else echo "same   $name ($(find "$work/new/$name" -type f | wc -l) files)"; fi
}
mkdir -p "$work/ref" "$work/new"
for c in "${cases[@]}" "keel_mpi2|$ex/keel.toml|${keel[*]}|1"; do
  IFS='|' read -r name scen args mpi <<<"$c"
  mpi=${mpi:-0}
  run_case "$ref" "$work/ref/$name" "$scen" "$args" "$mpi" || { echo "reference failed: $name"; cat "$work/ref/$name.log"; status=1; continue; }
  run_case "$new" "$work/new/$name" "$scen" "$args" "$mpi" || { echo "new failed: $name"; cat "$work/new/$name.log"; status=1; continue; }
  compare "$name"
done
exit $status
