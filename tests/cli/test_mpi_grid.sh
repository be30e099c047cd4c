#!/usr/bin/env bash
# The grid of ranks under mpirun: chosen for the region the particles can reach, not for the
# first particles (a pour's first sphere is a point, for which every grid costs nothing and
# 1 x 1 x P won: 95/254/1/0 particles on 4 ranks, imbalance infinite); a short periodic axis
# left uncut when another axis can be (3 ranks along a 0.0125 m period were refused); and
# simulation.ranks honoured, or refused when its product is not the rank count.
# Usage: test_mpi_grid.sh DEMMAT MPIEXEC
set -u
demmat=$1
mpiexec=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }

# 400 spheres poured onto a 0.2 m x 0.2 m floor: a bed one sphere thick (damped enough that
# they do not bounce back above 0.015 m, where a counter sees them fall)
cat > "$work/flatpour.toml" <<'TOML'
[simulation]
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
impact_speed = 2.0
domain = { min = [-0.01, -0.01, -0.05], max = [0.21, 0.21, 0.2], on_leaving = "remove" }
[materials.grain]
E = 5e6
nu = 0.3
gamma_n = 5000.0
gamma_t = 100.0
mu = 0.3
density = 2500.0
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[stages]]
name = "fill"
duration = 0.125
[[stages.insert]]
material = "grain"
region = { min = [0.0, 0.0, 0.02], max = [0.2, 0.2, 0.04] }
radius = { distribution = "uniform", min = 0.002, max = 0.003 }
count_per_second = 5000.0
count = 400
velocity = [0.0, 0.0, -0.5]
[output]
counters = { fallen = { point = [0.0, 0.0, 0.015], normal = [0.0, 0.0, -1.0] } }
TOML
mpi 4 "$demmat" run "$work/flatpour.toml" -o "$work/pour" -q || fail "the pour on 4 ranks"
# every poured sphere falls through z = 0.015 m onto the floor (the bed is one or two thick),
# counted by the rank that holds it at the step it crosses: the sum over ranks is the pour
/usr/bin/python3 - "$work/pour/series.csv" <<'PY' || fail "the counter over 4 ranks"
import csv, sys
last = list(csv.DictReader(open(sys.argv[1])))[-1]
inserted, removed, crossed = int(last["inserted"]), int(last["removed"]), float(last["fallen_crossed"])
assert inserted == 400 and inserted - removed <= crossed <= inserted, last
mass_in, mass_out, mass_crossed = (float(last[k]) for k in ("inserted_mass", "removed_mass", "fallen_crossed_mass"))
assert mass_in - mass_out - 1e-12 <= mass_crossed <= mass_in + 1e-12, last
PY
grid=$(json "$work/pour/run.json" "d['performance']['decomposition']")
[ "$grid" = "2 x 2 x 1 ranks" ] || fail "the pour's grid is '$grid', not 2 x 2 x 1"
imbalance=$(json "$work/pour/run.json" "d['performance']['load_imbalance']")
/usr/bin/python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 1.5 else 1)" "$imbalance" ||
  fail "the pour's load imbalance is $imbalance"
echo "pour onto a wide floor, 4 ranks: $grid, load imbalance $imbalance"
# run.json's memory is reduced over the ranks (it was the root's): the largest and the sum
/usr/bin/python3 - "$work/pour/run.json" <<'PY' || fail "run.json's memory is not reduced over the ranks"
import json, sys
p = json.load(open(sys.argv[1]))["performance"]
most, total = p["peak_memory_bytes"], p["peak_memory_bytes_all_ranks"]
assert most < total <= 4 * most, (most, total)
assert total / 400 <= p["peak_memory_per_particle_bytes"] <= total / 300, p  # the spheres that stayed
PY

# the user's grid, and a grid of another rank count refused before anything is written
mpi 4 "$demmat" run "$work/flatpour.toml" -o "$work/given" -q --set stages.fill.duration=0.01 \
  --set 'simulation.ranks=[1, 4, 1]' || fail "simulation.ranks = [1, 4, 1]"
grid=$(json "$work/given/run.json" "d['performance']['decomposition']")
[ "$grid" = "1 x 4 x 1 ranks" ] || fail "simulation.ranks = [1, 4, 1] gave '$grid'"
out=$(mpi 4 "$demmat" run "$work/flatpour.toml" -o "$work/wrong" -q --set 'simulation.ranks=[2, 1, 1]' 2>&1)
rc=$?
[ $rc -eq 2 ] || fail "simulation.ranks of 2 ranks on 4: exit $rc"
echo "$out" | grep -q "simulation.ranks: \[2, 1, 1\] is 2 ranks; this run has 4" || fail "message: $out"
[ ! -e "$work/wrong/run.json" ] || fail "a refused grid wrote run.json"

# a bed periodic along a short x (0.0125 m, less than 3 ghost reaches of 2 R_max + skin =
# 0.0058 m) and narrower along y (centres 0.010 m apart): 3 x 1 x 1 cuts the least area but
# cannot hold the reach (it was refused: "run on fewer ranks"); 1 x 3 x 1 can
cat > "$work/short.toml" <<'TOML'
[simulation]
integrator = "verlet"
dt = 1e-5
periodic = ["x"]
domain = { min = [0.0, 0.0, -0.01], max = [0.0125, 0.02, 0.1] }
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 20.0
mu = 0.3
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.0125, 0.02, 0.012] }
radius = 0.0025
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[stages]]
name = "settle"
duration = 0.002
TOML
mpi 3 "$demmat" run "$work/short.toml" -o "$work/short" -q || fail "3 ranks on a short periodic x"
grid=$(json "$work/short/run.json" "d['performance']['decomposition']")
[ "$grid" = "1 x 3 x 1 ranks; periodic x" ] || fail "the short periodic bed's grid is '$grid'"
echo "short periodic x, 3 ranks: $grid"
echo "PASS"
