"""Run under mpirun by tests/python/test_python_mpi.sh (not collected by pytest: its name does not
start with test_). Usage: mpirun -np N python3 mpi_script.py WORK SCENARIO OVERRIDE...

On every rank: a whole run with demmat.run (into WORK/py, compared by the shell script with
`mpirun demmat run`), and a distributed World stepped by hand, checkpointed, resumed from the
checkpoint (bitwise: the same bits for every particle the rank owns), with this rank's
particles (id, position) and the world's energies written to WORK/rank<R>.npz for the serial
check that follows.
"""
import os
import sys

import numpy as np

import demmat

work, scenario, overrides = sys.argv[1], sys.argv[2], sys.argv[3:]
rank, size = demmat.mpi_rank(), demmat.mpi_size()
assert size > 1, "run me under mpirun"

demmat.run(scenario, os.path.join(work, "py"), overrides=overrides)

s = demmat.load_scenario(scenario, overrides)
w = s.build_world()
assert w.particle_count == s.check()["particles"]  # every rank's share together
assert 0 < len(w.ids) < w.particle_count  # this rank's share alone
w.step(300)
w.set_material("grain", E=2e7)  # on every rank alike
w.step(300)
path = os.path.join(work, "world.bin")
s.save_world(w, path)
w.step(400)
again = s.load_world(path)
assert again.materials[0]["E"] == 2e7
again.step(400)
mine = dict(zip(w.ids.tolist(), map(tuple, w.positions)))
theirs = dict(zip(again.ids.tolist(), map(tuple, again.positions)))
assert mine == theirs, f"rank {rank}: the resumed world is not the straight one's"
energies = w.energies()
observed = w.observables()  # the one fused reduction gives the sums energies() gives
assert observed["kinetic"] == energies["kinetic"] and observed["rotational"] == energies["rotational"]
assert observed["particles"] == w.particle_count
np.savez(os.path.join(work, f"rank{rank}.npz"), ids=w.ids.copy(), positions=w.positions.copy(),
         kinetic=energies["kinetic"], count=w.particle_count)
print(f"rank {rank} of {size}: ok ({len(w.ids)} of {w.particle_count} particles)")
