#!/usr/bin/python3
"""Reading a run's outputs: run.json's record, series.csv's columns and the last particle frame
(with VTK from Debian's python3-vtk9).   /usr/bin/python3 examples/python/read_outputs.py OUTDIR"""
import csv, json, os, sys
outdir = sys.argv[1] if len(sys.argv) > 1 else "out/keel"
info = json.load(open(os.path.join(outdir, "run.json")))
print(f"{outdir}: {info['status']}, {info['derived']['particles']} particles, {info['performance']['steps']} steps "
      f"in {info['performance']['wall_time_s']:.1f} s")
for st in info["stages"]:
    print(f"  stage {st['name']}: {st['start_s']:.4g} .. {st['end_s']:.4g} s, ended by {st['ended_by']}")
rows = list(csv.DictReader(open(os.path.join(outdir, "series.csv"))))
walls = sorted({k[:-3] for k in rows[0] if k.endswith("_fy")})
print(f"  series.csv: {len(rows)} rows; walls {', '.join(walls)}; last kinetic energy {rows[-1]['kinetic_energy']} J")
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader  # noqa: E402
frames = sorted(f for f in os.listdir(outdir) if f.startswith("particles_") and f.endswith(".vtu"))
reader = vtkXMLUnstructuredGridReader()
reader.SetFileName(os.path.join(outdir, frames[-1]))
reader.Update()
grid = reader.GetOutput()
arrays = [grid.GetPointData().GetArrayName(k) for k in range(grid.GetPointData().GetNumberOfArrays())]
print(f"  {frames[-1]}: {grid.GetNumberOfPoints()} particles, arrays {', '.join(arrays)}")
