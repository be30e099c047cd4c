#!/usr/bin/python3
"""A bed built in code, with a body force from Python: spheres on a lattice fall onto a floor
while a horizontal 'wind' pushes each one (a per-particle force array the engine adds at every
step, World.add_particle_forces), the wind stiffening the bed's material halfway
(World.set_material); then the script reports where they came to rest.
    /usr/bin/python3 examples/python/bed_in_code.py [--small]"""
import sys
import numpy as np
import demmat

n = 4 if "--small" in sys.argv else 8
scenario = {
    "simulation": {"integrator": "verlet", "dt": 1e-5, "duration": 0.2, "gravity": [0.0, 0.0, -9.81]},
    "materials": {"sand": {"E": 1e7, "nu": 0.3, "gamma_n": 50.0, "mu": 0.4, "density": 2600.0}},
    "particles": [{"kind": "lattice", "material": "sand", "count": n ** 3, "radius": 0.002,
                   "region": {"min": [0.0, 0.0, 0.0], "max": [0.005 * n, 0.005 * n, 0.005 * n]},
                   "velocity_jitter": 0.01}],
    "walls": [{"name": "floor", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "material": "sand"}],
}
world = demmat.scenario_from_dict(scenario, name="bed_in_code").build_world()
wind = 2.0  # m/s^2 along x, as an acceleration: a per-particle body force F = m a
push = world.add_particle_forces()
forces = np.zeros((len(world.ids), 3))
forces[:, 0] = wind * world.masses
push.set(world.ids.copy(), forces)  # by id: the spatial sort reorders the slots, not the ids
world.step(1000)
world.set_material("sand", E=4e7)  # four times stiffer from here on
world.step(1000)
x = world.positions
print(f"{world.particle_count} spheres after {world.time:.3f} s (E = {world.materials[0]['E']:.0e} Pa): mean x drift {x[:, 0].mean():.4f} m, "
      f"floor force {world.walls[0].force[2]:.4f} N, kinetic energy {world.energies()['kinetic']:.3e} J")
assert np.all(x[:, 2] > 0), "a sphere fell through the floor"
