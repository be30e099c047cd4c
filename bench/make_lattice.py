#!/usr/bin/python3
"""Writes the initial state of shared/bench/lammps-settle.in as a demmat particle CSV, exactly as
LAMMPS creates it: spheres of R = 1 mm on a simple cubic lattice of spacing 2.04 R, offset by
half a spacing, nx x ny x (nz + 1) sites (LAMMPS's lattice region includes its upper z face,
which lies inside the taller box), ids 1.. in LAMMPS's creation order (x fastest, then y, then
z), and the input's golden-ratio velocities of the id. Usage: make_lattice.py nx ny nz out.csv"""
import math
import sys

nx, ny, nz, out = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
R = 0.001
sp = 2.04 * R


def frac(x):
    return x - math.floor(x)


with open(out, "w") as f:
    f.write("id,x,y,z,radius,vx,vy,vz\n")
    pid = 0
    for k in range(nz + 1):
        for j in range(ny):
            for i in range(nx):
                pid += 1
                v = [0.05 * (2 * frac(pid * c) - 1) for c in (0.6180339887, 0.7548776662, 0.5698402910)]
                f.write(f"{pid},{(i + 0.5) * sp!r},{(j + 0.5) * sp!r},{(k + 0.5) * sp!r},{R!r},"
                        f"{v[0]!r},{v[1]!r},{v[2]!r}\n")
print(f"{pid} particles -> {out}")
