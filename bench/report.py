#!/usr/bin/python3
"""Prints the table of bench/run.sh from what it left in WORK: LAMMPS logs (lammps_tT.log,
lammps_tT.rss from GNU time, in kB) and demmat run directories (demmat_INTEGRATOR_tT), for the
thread counts given. Usage: report.py WORK "1 2" [PHASES], PHASES naming LAMMPS's runs in order
(default "settle,dense"; demmat's stages carry the same names).

Columns: microseconds per particle-step of each timed phase; demmat/LAMMPS, the ratio to the
LAMMPS runs with as many MPI ranks as demmat has threads, measured in the same bench run; the
speed-up over the same code on one thread; peak resident memory per particle (the whole
process: LAMMPS per rank, from GNU time; demmat from getrusage). Repeated runs of either code
(lammps_tT.rN.log, directories demmat_INTEGRATOR_tT.rN: run N of the repeats) give the median
of each phase, the largest memory and the range of the runs; demmat/LAMMPS is then the ratio of
the medians, and "paired" the median of the ratios run by run (run N of demmat against run N of
LAMMPS, taken minutes apart, so a drift of the machine's speed cancels). Then the physics
check: the kinetic energy of both codes every 500 steps, and the settled bed (mean and top of
the centres) at the end, from the first run of each."""
import csv
import glob
import json
import os
import re
import statistics
import sys

work, threads = sys.argv[1], [int(t) for t in sys.argv[2].split()]
phases = (sys.argv[3] if len(sys.argv) > 3 else "settle,dense").split(",")
rows = []  # (code, threads, phase, {run number: us}, bytes per particle)


def repeat_of(path):
    """Run N of the repeats, from the .rN suffix of a log or directory (none: run 1)."""
    found = re.search(r"\.r(\d+)(?:\.log|/run\.json)$", path)
    return int(found.group(1)) if found else 1


def lammps_runs(t):
    """The LAMMPS runs on t ranks, each (log text, [(seconds, procs, steps, atoms)], peak kB, run number)."""
    runs = []
    for path in [f"{work}/lammps_t{t}.log"] + glob.glob(f"{work}/lammps_t{t}.r*.log"):
        if not os.path.exists(path):
            continue
        log = open(path).read()
        loops = re.findall(r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
        rss = path[: -len(".log")] + ".rss"
        kb = float(open(rss).read().split()[-1]) if os.path.exists(rss) else float("nan")
        runs.append((log, loops, kb, repeat_of(path)))
    return sorted(runs, key=lambda run: run[3])


for t in threads:
    runs = [run for run in lammps_runs(t) if len(run[1]) >= len(phases)]
    if runs:
        n = int(runs[0][1][0][3])
        mem = max(1024 * run[2] / n for run in runs)
        for k, phase in enumerate(phases):
            rows.append(("LAMMPS verlet", t, phase,
                         {run[3]: 1e6 * float(run[1][k][0]) / (int(run[1][k][2]) * int(run[1][k][3])) for run in runs},
                         mem))
    for integ in ("verlet", "verlet-scalar", "gear5"):
        paths = glob.glob(f"{work}/demmat_{integ}_t{t}/run.json") + glob.glob(f"{work}/demmat_{integ}_t{t}.r*/run.json")
        if not paths:
            continue
        runs = {repeat_of(path): json.load(open(path)) for path in paths}
        first = runs[min(runs)]
        mem = max(r["performance"].get("peak_memory_per_particle_bytes", float("nan")) for r in runs.values())
        kernel = first["performance"].get("pair_kernel", "")
        label = f"demmat {integ.replace('-scalar', '')}" + (f" {kernel}" if kernel else "")
        for k, st in enumerate(first["stages"]):
            rows.append((label, t, st["name"],
                         {n: 1e6 * r["stages"][k]["wall_time_s"] / (r["stages"][k]["steps"] * r["derived"]["particles"])
                          for n, r in runs.items()}, mem))

peers = {(t, ph): by_run for code, t, ph, by_run, _ in rows if code.startswith("LAMMPS")}
ones = {(code, ph): by_run for code, t, ph, by_run, _ in rows if t == 1}


def median(by_run):
    return statistics.median(by_run.values())


def paired(mine, peer):
    """The median, over the repeats both codes ran, of demmat's run N / LAMMPS's run N."""
    both = set(mine) & set(peer)
    return statistics.median(mine[n] / peer[n] for n in both) if len(both) > 1 else None


print(f"\n{'code':22} {'threads':>7} {'phase':7} {'us/particle-step':>17} {'demmat/LAMMPS':>14} {'paired':>7} "
      f"{'speed-up':>9} {'B/particle':>11} {'runs':>5} {'range':>15}")
for code, t, ph, by_run, mem in rows:
    us = median(by_run)
    peer = peers.get((t, ph)) if not code.startswith("LAMMPS") else None
    ratio = f"{us / median(peer):.2f}" if peer else ""
    pair = paired(by_run, peer) if peer else None
    pair = f"{pair:.2f}" if pair is not None else ""
    speedup = f"{median(ones[(code, ph)]) / us:.2f}" if (code, ph) in ones and t > 1 else ""
    spread = f"{min(by_run.values()):.4f}-{max(by_run.values()):.4f}" if len(by_run) > 1 else ""
    print(f"{code:22} {t:7d} {ph:7} {us:17.4f} {ratio:>14} {pair:>7} {speedup:>9} {mem:11.0f} {len(by_run):5d} {spread:>15}")

# physics: kinetic energy every 500 steps (LAMMPS's thermo interval) and the settled bed
t = threads[0]
got = lammps_runs(t)
series_path = f"{work}/demmat_verlet_t{t}/series.csv"
if got and os.path.exists(series_path):
    log = got[0][0]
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
