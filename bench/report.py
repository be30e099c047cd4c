#!/usr/bin/python3
"""Prints the table of bench/run.sh from what it left in WORK: LAMMPS logs (lammps_tT.log,
lammps_tT.rss from GNU time, in kB) and demmat run directories (demmat_INTEGRATOR_tT), for the
thread counts given. Usage: report.py WORK "1 2" [PHASES], PHASES naming LAMMPS's runs in order
(default "settle,dense"; demmat's stages carry the same names).

Columns: microseconds per particle-step of each timed phase; demmat/LAMMPS, the ratio to the
LAMMPS run with as many MPI ranks as demmat has threads, measured in the same bench run; the
speed-up over the same code on one thread; peak resident memory per particle (the whole
process: LAMMPS per rank, from GNU time; demmat from getrusage). Repeated demmat runs
(directories demmat_INTEGRATOR_tT.rN) give the median of each phase, the largest memory and
the range of the runs. Then the physics check: the
kinetic energy of both codes every 500 steps, and the settled bed (mean and top of the centres)
at the end."""
import csv
import glob
import json
import os
import re
import statistics
import sys

work, threads = sys.argv[1], [int(t) for t in sys.argv[2].split()]
phases = (sys.argv[3] if len(sys.argv) > 3 else "settle,dense").split(",")
rows = []  # (code, threads, phase, us, bytes per particle, runs, (lowest, highest))


def lammps(t):
    path = f"{work}/lammps_t{t}.log"
    if not os.path.exists(path):
        return None
    log = open(path).read()
    loops = re.findall(r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
    rss = f"{work}/lammps_t{t}.rss"
    kb = float(open(rss).read().split()[-1]) if os.path.exists(rss) else float("nan")
    return log, loops, kb


for t in threads:
    got = lammps(t)
    if got and len(got[1]) >= len(phases):
        _, loops, kb = got
        n = int(loops[0][3])
        for phase, (sec, _, steps, atoms) in zip(phases, loops):
            us = 1e6 * float(sec) / (int(steps) * int(atoms))
            rows.append(("LAMMPS verlet", t, phase, us, 1024 * kb / n, 1, (us, us)))
    for integ in ("verlet", "verlet-scalar", "gear5"):
        paths = sorted(glob.glob(f"{work}/demmat_{integ}_t{t}/run.json") + glob.glob(f"{work}/demmat_{integ}_t{t}.r*/run.json"))
        if not paths:
            continue
        runs = [json.load(open(path)) for path in paths]
        mem = max(r["performance"].get("peak_memory_per_particle_bytes", float("nan")) for r in runs)
        for k, st in enumerate(runs[0]["stages"]):
            us = [1e6 * r["stages"][k]["wall_time_s"] / (r["stages"][k]["steps"] * r["derived"]["particles"])
                  for r in runs]
            kernel = runs[0]["performance"].get("pair_kernel", "")
            label = f"demmat {integ.replace('-scalar', '')}" + (f" {kernel}" if kernel else "")
            rows.append((label, t, st["name"], statistics.median(us), mem, len(us), (min(us), max(us))))

ref = {(t, ph): us for code, t, ph, us, *_ in rows if code.startswith("LAMMPS")}
one = {(code, ph): us for code, t, ph, us, *_ in rows if t == 1}
print(f"\n{'code':22} {'threads':>7} {'phase':7} {'us/particle-step':>17} {'demmat/LAMMPS':>14} {'speed-up':>9} "
      f"{'B/particle':>11} {'runs':>5} {'range':>15}")
for code, t, ph, us, mem, count, (low, high) in rows:
    ratio = f"{us / ref[(t, ph)]:.2f}" if (t, ph) in ref and not code.startswith("LAMMPS") else ""
    speedup = f"{one[(code, ph)] / us:.2f}" if (code, ph) in one and t > 1 else ""
    spread = f"{low:.4f}-{high:.4f}" if count > 1 else ""
    print(f"{code:22} {t:7d} {ph:7} {us:17.4f} {ratio:>14} {speedup:>9} {mem:11.0f} {count:5d} {spread:>15}")

# physics: kinetic energy every 500 steps (LAMMPS's thermo interval) and the settled bed
t = threads[0]
got = lammps(t)
series_path = f"{work}/demmat_verlet_t{t}/series.csv"
if got and os.path.exists(series_path):
    log = got[0]
    demmat_ke = {int(r["step"]): float(r["kinetic_energy"]) for r in csv.DictReader(open(series_path))}
    thermo = {int(m[0]): float(m[2]) for m in
              re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s*$", log, re.M)}
    print(f"\n{'step':>6} {'KE LAMMPS (J)':>14} {'KE demmat (J)':>14} {'demmat/LAMMPS':>14}")
    for step in sorted(thermo):
        if step in demmat_ke and step % 1500 == 0:
            ratio = demmat_ke[step] / thermo[step] if thermo[step] > 0 else float("nan")
            print(f"{step:6d} {thermo[step]:14.4g} {demmat_ke[step]:14.4g} {ratio:14.3f}")
    bed = re.findall(r"^\s*\d+\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s*$", log.split("BED")[-1], re.M) if "BED" in log else []
    frames = sorted(glob.glob(f"{work}/demmat_verlet_t{t}/particles_*.vtu"))
    if frames and "settle" in phases:
        try:
            import vtk
            from vtk.util import numpy_support
            reader = vtk.vtkXMLUnstructuredGridReader()
            reader.SetFileName(frames[-1])
            reader.Update()
            z = numpy_support.vtk_to_numpy(reader.GetOutput().GetPoints().GetData())[:, 2]
            line = f"\nsettled bed, centres: demmat mean z = {z.mean() * 1e3:.3f} mm, top = {z.max() * 1e3:.3f} mm"
            if bed:
                top, mean = (float(v) for v in bed[-1])
                line += (f"; LAMMPS mean z = {mean * 1e3:.3f} mm, top = {top * 1e3:.3f} mm"
                         f" (ratio of means {z.mean() / mean:.4f})")
            print(line)
        except ImportError:
            print("(python3-vtk9 missing: no bed height for demmat)")
