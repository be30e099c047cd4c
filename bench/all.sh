#!/usr/bin/env bash
# The whole benchmark of docs/performance.md in one command: problem (a), the keel slab
# (bench/keel.sh), and problem (b), the box of shared/bench/lammps-settle.in at 10,648 spheres
# (bench/run.sh), each with 1 and 2 threads / MPI ranks, against LAMMPS; both codes' runs of (b)
# three times each, in turn (medians). About 20 minutes.
# `bench/all.sh full` adds (b) at 104,742 spheres against LAMMPS (velocity Verlet, both codes three
# times: about an hour more) and at 1,045,528 spheres for demmat alone, velocity Verlet on
# 2 threads (about 26 minutes more).
set -euo pipefail
cd "$(dirname "$0")/.."
bash bench/keel.sh 500000 "1 2"
bash bench/run.sh 22 22 21 12000 3000 "1 2" lammps "verlet gear5" 3
if [ "${1:-}" = full ]; then
  bash bench/run.sh 69 69 21 12000 3000 "1 2" lammps verlet 3
  bash bench/run.sh 218 218 21 12000 1000 "2" nolammps verlet
fi
