#!/usr/bin/python3
"""Reads a finished run's output directory back with VTK and checks it is consistent:
run.json complete, series.csv rows in time order with the stages, every .pvd entry a readable
file with the right TIME, the last frame's tracked particle equal to the series' last row, and
f_i (force_sum, eq 44) bounding the total force together with gravity and drag. Usage: check_run_output.py OUTDIR"""
import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import vtk
from vtk.util.numpy_support import vtk_to_numpy

out = sys.argv[1]


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


run = json.load(open(os.path.join(out, "run.json")))
if run["status"] != "completed":
    fail(f"status {run['status']}")
if run["derived"]["particles"] <= 0 or run["performance"]["steps"] <= 0:
    fail("run.json figures")
if [s["name"] for s in run["stages"]] != ["fall", "rest"]:
    fail("stages in run.json")

rows = list(csv.DictReader(open(os.path.join(out, "series.csv"))))
times = [float(r["time"]) for r in rows]
if any(b <= a for a, b in zip(times, times[1:])):
    fail("series times not increasing (duplicated or out-of-order rows)")
if abs(times[-1] - 0.07) > 1e-9 or len(rows) < 70:
    fail(f"series ends at {times[-1]} with {len(rows)} rows")
if {r["stage"] for r in rows} != {"fall", "rest"}:
    fail("series stages")

for kind in ("particles", "walls", "contacts"):
    pvd = ET.parse(os.path.join(out, f"{kind}.pvd")).getroot()
    entries = pvd.findall(".//DataSet")
    if len(entries) < 8:
        fail(f"{kind}.pvd has {len(entries)} frames")
    for e in entries:
        path = os.path.join(out, e.get("file"))
        reader = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkXMLPolyDataReader()
        reader.SetFileName(path)
        reader.Update()
        data = reader.GetOutput()
        t = data.GetFieldData().GetArray("TIME").GetValue(0)
        if abs(t - float(e.get("timestep"))) > 1e-12:
            fail(f"{path}: TIME {t} != pvd {e.get('timestep')}")
    last = path

# the last particle frame against the series' last row
pvd = ET.parse(os.path.join(out, "particles.pvd")).getroot()
path = os.path.join(out, pvd.findall(".//DataSet")[-1].get("file"))
reader = vtk.vtkXMLUnstructuredGridReader()
reader.SetFileName(path)
reader.Update()
grid = reader.GetOutput()
pts = vtk_to_numpy(grid.GetPoints().GetData())
pd = grid.GetPointData()
ids = list(vtk_to_numpy(pd.GetArray("id")))
if grid.GetNumberOfPoints() != run["derived"]["particles"]:
    fail("particle count")
k = ids.index(0)
for axis, col in enumerate(("p0_x", "p0_y", "p0_z")):
    if abs(pts[k][axis] - float(rows[-1][col])) > 1e-8:
        fail(f"tracked particle {col}: vtu {pts[k][axis]} series {rows[-1][col]}")
fsum = vtk_to_numpy(pd.GetArray("force_sum"))
force = vtk_to_numpy(pd.GetArray("force"))
radius = vtk_to_numpy(pd.GetArray("radius"))
velocity = vtk_to_numpy(pd.GetArray("velocity"))
contacts = vtk_to_numpy(pd.GetArray("contacts"))
for i in range(len(fsum)):
    mass = 2500.0 * 4.0 / 3.0 * math.pi * radius[i] ** 3
    # the total force is the contact forces plus gravity plus the rest stage's drag (5 1/s):
    # |F| <= f_i + m g + 5 m |v|
    bound = fsum[i] + mass * 9.81 + 5.0 * mass * math.sqrt(sum(c * c for c in velocity[i]))
    if math.sqrt(sum(c * c for c in force[i])) > bound * (1 + 1e-9):
        fail(f"particle {ids[i]}: |F| exceeds f_i + m g + drag")
    if contacts[i] == 0 and fsum[i] != 0:
        fail("f_i without contacts")
if contacts.sum() == 0:
    fail("the settled bed has no contacts")
print("run output ok:", len(rows), "series rows,", len(ids), "particles")
