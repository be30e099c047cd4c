#!/usr/bin/python3
"""Compares the keel forces of bench/keel_force.sh's summary (CSV: seed, E, code, rule,
mean_keel_fy_N, samples, wall_s): for each E, demmat with LAMMPS's conventions
(spring_direction) and with the paper's rule (slip_velocity), each against LAMMPS on the same
beds, paired by seed. Prints per bed the means, then the mean over the beds of each code, the
paired relative difference (demmat - LAMMPS) / LAMMPS as mean +- standard deviation over the
beds, its t statistic and whether it is significant at 5 % (two-sided Student t, n - 1 degrees
of freedom), and the difference the sliding rule makes. Rows with rule
spring_direction_two_walls (bench/keel_force_split.sh: the keel's flanks as two walls, as
LAMMPS's two region fixes are) and spring_direction_lammps_keel (bench/keel_force_prism.sh:
LAMMPS's two prisms as two STL walls) get their own comparisons. Usage: keel_force_report.py SUMMARY.csv"""
import csv
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts", "post"))
from stats import t_critical  # noqa: E402


rows = list(csv.DictReader(open(sys.argv[1])))
by = {}
for r in rows:
    key = (float(r["E"]), r["code"], r["rule"])
    by.setdefault(key, {})[int(r["seed"])] = float(r["mean_keel_fy_N"])
moduli = sorted({k[0] for k in by})
for E in moduli:
    lammps = by.get((E, "lammps", "spring_direction"), {})
    print(f"E = {E:g} Pa: mean keel F_y (N) per bed")
    print(f"{'seed':>5} {'LAMMPS':>10} {'demmat CS':>10} {'demmat paper':>13} {'CS two walls':>13} "
          f"{'CS LAMMPS keel':>15}")
    cs = by.get((E, "demmat", "spring_direction"), {})
    paper = by.get((E, "demmat", "slip_velocity"), {})
    two = by.get((E, "demmat", "spring_direction_two_walls"), {})
    shape = by.get((E, "demmat", "spring_direction_lammps_keel"), {})
    for seed in sorted(lammps):
        print(f"{seed:>5} {lammps[seed]:10.4f} {cs.get(seed, math.nan):10.4f} {paper.get(seed, math.nan):13.4f} "
              f"{two.get(seed, math.nan):13.4f} {shape.get(seed, math.nan):15.4f}")
    for name, demmat in (("spring_direction (LAMMPS's rule)", cs), ("slip_velocity (the paper's rule)", paper),
                         ("spring_direction, the flanks as two walls", two),
                         ("spring_direction, LAMMPS's keel (two prisms)", shape)):
        seeds = sorted(set(lammps) & set(demmat))
        if len(seeds) < 2:
            continue
        rel = [(demmat[s] - lammps[s]) / lammps[s] for s in seeds]
        mean_ratio = statistics.mean(demmat[s] for s in seeds) / statistics.mean(lammps[s] for s in seeds)
        m, sd = statistics.mean(rel), statistics.stdev(rel)
        t = m / (sd / math.sqrt(len(rel))) if sd > 0 else math.inf
        verdict = "significant" if abs(t) > t_critical(len(rel) - 1) else "not significant"
        print(f"  demmat {name}: mean over {len(seeds)} beds / LAMMPS's = {mean_ratio:.3f}; paired difference "
              f"{100 * m:+.1f} +- {100 * sd:.1f} % (t = {t:.2f}, {verdict} at 5 %)")
    seeds = sorted(set(cs) & set(paper))
    if len(seeds) >= 2:
        rel = [(paper[s] - cs[s]) / cs[s] for s in seeds]
        print(f"  the paper's rule against the spring-direction rule, same code and beds: "
              f"{100 * statistics.mean(rel):+.1f} +- {100 * statistics.stdev(rel):.1f} %")
