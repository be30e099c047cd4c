#!/usr/bin/env bash
# Benchmark problem (b): demmat against LAMMPS on shared/bench/lammps-settle.in, same initial
# state, dt, step counts and skin, velocity Verlet in both (Gear in demmat as an extra row).
# Prints microseconds per particle-step per phase and the ratio, plus the settled bed height
# and kinetic energy of both codes. Usage: bench/run.sh [nx ny nz nsettle ndense [threads]]
set -euo pipefail
cd "$(dirname "$0")/.."
nx=${1:-22}; ny=${2:-22}; nz=${3:-21}; nsettle=${4:-12000}; ndense=${5:-3000}; threads=${6:-1}
command -v lmp > /dev/null || { export DEBIAN_FRONTEND=noninteractive; apt-get install -y -q --no-install-recommends lammps > /dev/null; }
[ -x build/demmat ] || bash scripts/setup.sh > /dev/null
work=out/bench/${nx}x${ny}x${nz}
mkdir -p "$work"
/usr/bin/python3 bench/make_lattice.py "$nx" "$ny" "$nz" "$work/lattice.csv"
cp bench/box_lammps_equivalent.toml "$work/box.toml"
sp=0.00204
lx=$(/usr/bin/python3 -c "print($nx*$sp)"); ly=$(/usr/bin/python3 -c "print($ny*$sp)"); lz=$(/usr/bin/python3 -c "print($nz*$sp*1.3)")
ts=$(/usr/bin/python3 -c "print($nsettle*1e-5)"); td=$(/usr/bin/python3 -c "print($ndense*1e-5)")
sets=(--set "walls.x_high.point=[$lx, 0.0, 0.0]" --set "walls.y_high.point=[0.0, $ly, 0.0]"
      --set "walls.lid.point=[0.0, 0.0, $lz]" --set "stages.settle.duration=$ts" --set "stages.dense.duration=$td")
# walls are an array of tables: --set walls.NAME.key picks the entry by name
echo "== LAMMPS ($threads MPI rank(s))"
(cd "$work" && if [ "$threads" -gt 1 ]; then mpirun --allow-run-as-root -np "$threads" lmp -in "$PWD/../../../shared/bench/lammps-settle.in" \
   -var nx "$nx" -var ny "$ny" -var nz "$nz" -var nsettle "$nsettle" -var ndense "$ndense" -log lammps.log > /dev/null;
   else lmp -in ../../../../shared/bench/lammps-settle.in -var nx "$nx" -var ny "$ny" -var nz "$nz" \
   -var nsettle "$nsettle" -var ndense "$ndense" -log lammps.log > /dev/null; fi) || true
for integrator in verlet gear5; do
  echo "== demmat ($integrator, $threads thread(s))"
  ./build/demmat run "$work/box.toml" "${sets[@]}" --set simulation.integrator=$integrator --threads "$threads" -q -o "$work/demmat_$integrator"
done
/usr/bin/python3 - "$work" <<'PY'
import json, re, sys, csv
work = sys.argv[1]
log = open(f"{work}/lammps.log").read()
loops = [(float(t), int(s), int(n)) for t, s, n in re.findall(r"Loop time of ([0-9.e+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", log)]
rows = []
if len(loops) >= 2:
    for name, (t, s, n) in zip(("settle", "dense"), loops[:2]):
        rows.append(("LAMMPS verlet", name, 1e6 * t / (s * n)))
for integ in ("verlet", "gear5"):
    run = json.load(open(f"{work}/demmat_{integ}/run.json"))
    n = run["derived"]["particles"]
    for st in run["stages"]:
        rows.append((f"demmat {integ}", st["name"], 1e6 * st["wall_time_s"] / (st["steps"] * n)))
print(f"\n{'code':16} {'phase':7} {'us/particle-step':>17} {'demmat/LAMMPS':>14}")
ref = {r[1]: r[2] for r in rows if r[0].startswith("LAMMPS")}
for code, phase, us in rows:
    ratio = f"{us / ref[phase]:.2f}" if phase in ref and not code.startswith("LAMMPS") else ""
    print(f"{code:16} {phase:7} {us:17.3f} {ratio:>14}")
# kinetic energy decay, both codes every 500 steps (LAMMPS's thermo interval): same physics?
series = list(csv.DictReader(open(f"{work}/demmat_verlet/series.csv")))
demmat_ke = {int(r["step"]): float(r["kinetic_energy"]) for r in series}
thermo = {int(m[0]): float(m[2]) for m in re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s*$", log, re.M)}
print(f"\n{'step':>6} {'KE LAMMPS (J)':>14} {'KE demmat (J)':>14}")
for step in sorted(thermo):
    if step in demmat_ke:
        print(f"{step:6d} {thermo[step]:14.4g} {demmat_ke[step]:14.4g}")
PY
