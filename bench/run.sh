#!/usr/bin/env bash
# Benchmark problem (b): demmat against LAMMPS on shared/bench/lammps-settle.in (copied
# unchanged to bench/lammps-settle.in, so a checkout runs it on its own), same initial
# state, dt, step counts and skin, velocity Verlet in both (Gear in demmat as an extra row), for
# each thread count (LAMMPS: as many MPI ranks). Prints microseconds per particle-step per phase,
# the ratio demmat/LAMMPS measured pair by pair in this run, the peak memory per particle, and
# the kinetic energy and bed height of both codes (same physics?).
# Usage: bench/run.sh [nx ny nz nsettle ndense ["THREADS..."] [lammps|nolammps] ["INTEGRATORS..."] [REPEATS]]
#   INTEGRATORS: verlet, gear5, and verlet-scalar (Verlet with the scalar pair loop)
#   defaults: 22 22 21 12000 3000 "1 2" lammps "verlet gear5" 1   (10,648 spheres)
# REPEATS > 1 runs both codes that many times, in turn (LAMMPS on each rank count, then demmat on
# each thread count, then the next repeat: this VM's speed drifts within minutes, and runs taken
# in turn share the drift), and reports the median and range of each phase and the ratios of the
# medians and of the runs taken together (bench/report.py).
set -euo pipefail
cd "$(dirname "$0")/.."
nx=${1:-22}; ny=${2:-22}; nz=${3:-21}; nsettle=${4:-12000}; ndense=${5:-3000}; thread_list=${6:-"1 2"}; peer=${7:-lammps}; integrators=${8:-"verlet gear5"}
repeats=${9:-1}
if [ "$peer" = lammps ] && { ! command -v lmp > /dev/null || [ ! -x /usr/bin/time ]; }; then
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends lammps openmpi-bin time > /dev/null
fi
[ -x build/demmat ] || bash scripts/setup.sh > /dev/null
root=$PWD
source bench/box_setup.sh
box_setup "$nx" "$ny" "$nz" "$nsettle" "$ndense"
rm -rf "$work"/demmat_* "$work"/lammps_t*  # a report reads only this invocation's runs
for repeat in $(seq "$repeats"); do
  suffix=""; [ "$repeat" -gt 1 ] && suffix=".r$repeat"
  if [ "$peer" = lammps ]; then
    for threads in $thread_list; do
      echo "== LAMMPS ($threads MPI rank(s), run $repeat of $repeats)"
      launcher=(); [ "$threads" -gt 1 ] && launcher=(mpirun --allow-run-as-root --oversubscribe -np "$threads")
      (cd "$work" && /usr/bin/time -f %M -o "lammps_t$threads$suffix.rss" "${launcher[@]}" lmp -in "$root/bench/lammps_bed.in" \
         -var input "$root/bench/lammps-settle.in" -var nx "$nx" -var ny "$ny" -var nz "$nz" -var nsettle "$nsettle" \
         -var ndense "$ndense" -log "lammps_t$threads$suffix.log" -screen none) ||
        echo "LAMMPS failed (see $work/lammps_t$threads$suffix.log)"
    done
  fi
  for threads in $thread_list; do
    for integrator in $integrators; do
      echo "== demmat ($integrator, $threads thread(s), run $repeat of $repeats)"
      # verlet-scalar: velocity Verlet with the scalar pair loop (--scalar-kernel), the vectorised
      # kernel's baseline in the same run
      kernel=(); [ "${integrator#*-}" = scalar ] && kernel=(--scalar-kernel)
      ./build/demmat run "$work/box.toml" "${sets[@]}" --set simulation.integrator="${integrator%-scalar}" --threads "$threads" \
        -q --force "${kernel[@]}" -o "$work/demmat_${integrator}_t$threads$suffix"
    done
  done
done
/usr/bin/python3 bench/report.py "$work" "$thread_list"
