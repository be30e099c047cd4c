#!/usr/bin/env bash
# Benchmark problem (a): the paper's keel slab at its scale. demmat settles the bed of
# examples/keel.toml at E = 1e8 Pa (dt = 1e-6 s; G from E and nu, as LAMMPS's hertz/material
# derives it) and places the keel on it; bench/keel_bed.py writes that state for both codes;
# then LAMMPS (bench/keel_lammps.in) and demmat (bench/keel_penetrate.toml) drive the keel
# 0.1 m/s into it for the same steps with velocity Verlet (and Gear in demmat), for each thread
# count (LAMMPS: MPI ranks). Prints the same table as bench/run.sh.
# Usage: bench/keel.sh [NSTEPS ["THREADS..."]]   defaults: 500000 (0.5 s) "1 2"
set -euo pipefail
cd "$(dirname "$0")/.."
nsteps=${1:-500000}; thread_list=${2:-"1 2"}
if ! command -v lmp > /dev/null || [ ! -x /usr/bin/time ]; then
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends lammps openmpi-bin time > /dev/null
fi
[ -x build/demmat ] || bash scripts/setup.sh > /dev/null
root=$PWD
work=out/bench/keel
mkdir -p "$work"
rm -rf "$work"/demmat_*  # a report reads only this invocation's runs
echo "== demmat: settling the E = 1e8 bed and placing the keel"
./build/demmat run examples/keel.toml --set materials.grain.E=1e8 --set materials.grain.G=4.1666666666666664e7 \
  --set simulation.dt=1e-6 --set stages.penetrate.duration=1e-6 --set output.contacts=false -q --force -o "$work/bed_run"
/usr/bin/python3 bench/keel_bed.py "$work/bed_run" 2000 "$work"
read -r tipx tipy < "$work/keel.txt"
read -r lcx rcx cy duration < <(/usr/bin/python3 -c "print($tipx - 0.02, $tipx + 0.02, $tipy + 0.03464, $nsteps * 1e-6)")
cp bench/keel_penetrate.toml "$work/keel.toml"
sets=(--set "walls.keel_left.center=[$lcx, $cy, 0.005]" --set "walls.keel_right.center=[$rcx, $cy, 0.005]"
      --set "stages.penetrate.duration=$duration")
for threads in $thread_list; do
  echo "== LAMMPS ($threads MPI rank(s))"
  launcher=(); [ "$threads" -gt 1 ] && launcher=(mpirun --allow-run-as-root --oversubscribe -np "$threads")
  (cd "$work" && /usr/bin/time -f %M -o "lammps_t$threads.rss" "${launcher[@]}" lmp -in "$root/bench/keel_lammps.in" \
     -var tipx "$tipx" -var tipy "$tipy" -var nsteps "$nsteps" -log "lammps_t$threads.log" -screen none) \
     || echo "LAMMPS failed (see $work/lammps_t$threads.log)"
  for integrator in verlet gear5; do
    echo "== demmat ($integrator, $threads thread(s))"
    ./build/demmat run "$work/keel.toml" "${sets[@]}" --set simulation.integrator=$integrator --threads "$threads" \
      -q --force -o "$work/demmat_${integrator}_t$threads"
  done
done
/usr/bin/python3 bench/report.py "$work" "$thread_list" penetrate
