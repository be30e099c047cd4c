#!/usr/bin/env bash
# The Python module under mpirun, 2 ranks of one thread: demmat.run writes what `mpirun demmat
# run` writes (every output byte for byte but the two files that name the process), and a
# distributed World driven by hand (stepped, a material changed, checkpointed and resumed
# bitwise: tests/python/mpi_script.py) agrees with the same World on one process to round-off
# (another order of the force sums). Usage: test_python_mpi.sh DEMMAT MPIEXEC SOURCE_DIR
set -u
demmat=$1
mpiexec=$2
src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/../cli/lib.sh"

scenario=$src/examples/keel.toml
set -- particles.0.count=300 stages.settle.duration=0.05 stages.penetrate.duration=0.01 output.vtk_interval=0.02
sets=()
for o in "$@"; do sets+=(--set "$o"); done

mpi 2 /usr/bin/python3 "$src/tests/python/mpi_script.py" "$work" "$scenario" "$@" || fail "the Python ranks failed"
mpi 2 "$demmat" run "$scenario" -o "$work/cli" "${sets[@]}" > /dev/null || fail "mpirun demmat run failed"
n=0
for f in $(cd "$work/cli" && ls); do
  case $f in run.json|resume.toml|.demmat.lock) continue ;; esac
  cmp -s "$work/cli/$f" "$work/py/$f" || fail "demmat.run under mpirun: $f differs from the command line's"
  n=$((n + 1))
done
[ "$n" -gt 20 ] || fail "only $n files compared"
[ "$(ls "$work/cli")" = "$(ls "$work/py")" ] || fail "different sets of files"

# the same World on one process: positions to round-off, the same kinetic energy to 1e-9
/usr/bin/python3 - "$work" "$scenario" "$@" <<'PY' || fail "the distributed World does not agree with one process"
import sys
import numpy as np
import demmat
work, scenario, overrides = sys.argv[1], sys.argv[2], sys.argv[3:]
s = demmat.load_scenario(scenario, overrides)
w = s.build_world()
w.step(300)
w.set_material("grain", E=2e7)
w.step(700)
ranks = [np.load(f"{work}/rank{r}.npz") for r in range(2)]
ids = np.concatenate([r["ids"] for r in ranks])
assert len(ids) == len(set(ids.tolist())) == w.particle_count == int(ranks[0]["count"]), "particles lost or doubled"
order = np.argsort(w.ids)
positions = np.concatenate([r["positions"] for r in ranks])[np.argsort(ids)]
worst = np.abs(positions - w.positions[order]).max()
assert worst < 1e-9, f"positions {worst} m apart"
kinetic = w.energies()["kinetic"]
assert abs(float(ranks[0]["kinetic"]) - kinetic) <= 1e-9 * kinetic, (float(ranks[0]["kinetic"]), kinetic)
print(f"one process and two ranks agree: positions within {worst:.2e} m")
PY
echo "python under mpirun: ok ($n files the same)"
