#!/usr/bin/python3
"""Turns the last frame of a demmat keel run (the settled E = 1e8 bed with the keel placed on
it, see bench/keel.sh) into the common starting state of benchmark problem (a):
  bed.csv   particles for demmat (id, x, y, z, radius, vx, vy, vz, wx, wy, wz)
  bed.data  the same for LAMMPS's read_data (atom_style sphere: id type diameter density x y z,
            and a Velocities section with v and omega)
  keel.txt  the keel tip's x and y (m), from the walls frame
Usage: keel_bed.py RUN_DIR DENSITY OUT_DIR"""
import glob
import sys

import vtk
from vtk.util import numpy_support

run, density, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]


def last(pattern, reader_class):
    frames = sorted(glob.glob(f"{run}/{pattern}"))
    if not frames:
        sys.exit(f"keel_bed.py: no {pattern} in {run}")
    reader = reader_class()
    reader.SetFileName(frames[-1])
    reader.Update()
    return reader.GetOutput()


grid = last("particles_*.vtu", vtk.vtkXMLUnstructuredGridReader)
point_data = grid.GetPointData()
x = numpy_support.vtk_to_numpy(grid.GetPoints().GetData())
field = {name: numpy_support.vtk_to_numpy(point_data.GetArray(name))
         for name in ("id", "radius", "velocity", "angular_velocity")}
n = len(x)
with open(f"{out}/bed.csv", "w") as f:
    f.write("id,x,y,z,radius,vx,vy,vz,wx,wy,wz\n")
    for k in range(n):
        v, w = field["velocity"][k], field["angular_velocity"][k]
        f.write(f"{int(field['id'][k]) + 1},{x[k, 0]!r},{x[k, 1]!r},{x[k, 2]!r},{float(field['radius'][k])!r},"
                f"{v[0]!r},{v[1]!r},{v[2]!r},{w[0]!r},{w[1]!r},{w[2]!r}\n")
with open(f"{out}/bed.data", "w") as f:
    f.write(f"demmat keel bed ({n} spheres)\n\n{n} atoms\n1 atom types\n\n"
            "0 0.25 xlo xhi\n0 0.6 ylo yhi\n0 0.01 zlo zhi\n\nAtoms # sphere\n\n")
    for k in range(n):
        f.write(f"{int(field['id'][k]) + 1} 1 {2 * float(field['radius'][k])!r} {density!r} "
                f"{x[k, 0]!r} {x[k, 1]!r} {x[k, 2]!r}\n")
    f.write("\nVelocities\n\n")
    for k in range(n):
        v, w = field["velocity"][k], field["angular_velocity"][k]
        f.write(f"{int(field['id'][k]) + 1} {v[0]!r} {v[1]!r} {v[2]!r} {w[0]!r} {w[1]!r} {w[2]!r}\n")

walls = last("walls_*.vtp", vtk.vtkXMLPolyDataReader)
index = numpy_support.vtk_to_numpy(walls.GetCellData().GetArray("wall_index"))
points = numpy_support.vtk_to_numpy(walls.GetPoints().GetData())
tip = None
for c in range(walls.GetNumberOfCells()):
    if index[c] < 5:  # floor, left, right, front, back come first in examples/keel.toml
        continue
    ids = walls.GetCell(c).GetPointIds()
    for k in range(ids.GetNumberOfIds()):
        p = points[ids.GetId(k)]
        if tip is None or p[1] < tip[1]:
            tip = p
open(f"{out}/keel.txt", "w").write(f"{tip[0]!r} {tip[1]!r}\n")
print(f"{n} particles, keel tip at x = {tip[0]:.6f} m, y = {tip[1]:.6f} m -> {out}")
