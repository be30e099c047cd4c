#!/usr/bin/python3
"""The keel penetration study of the paper (section 5): which reading of the paper reproduces it.

    /usr/bin/python3 scripts/keel_study.py run [--rule paper] [--G 0.3E] [--grains radii]
            [--bed stiffened] [--E 1e6 1e8] [--seeds 1-5] [--jobs 2]
    /usr/bin/python3 scripts/keel_study.py collect
    /usr/bin/python3 scripts/keel_study.py report
    /usr/bin/python3 scripts/keel_study.py peaks [--rule ...] [--E 1e8] [--tau 0.005 0.01 0.02]

A *reading* is one answer to each question the paper leaves open (issue 14):

  --rule    paper: at the Coulomb limit friction opposes the slip velocity (eq 17);
            spring: the trial spring-dashpot force is scaled back along its own direction
            (Cundall-Strack, LAMMPS's rule).
  --G       printed: G = 0.3e6 Pa at every E, as Table 3 prints it; 0.3E: G = 0.3 E.
  --grains  radii: Table 3's "3-5 mm" as radii, 600 spheres, slab a = 2 R_max = 10 mm thick;
            diameters: as diameters, 2000 spheres (the paper's "about 2000"), a = 5 mm.
  --bed     stiffened: settled at E = 1e6 stiffness, then stiffened under a strong drag and
            relaxed 0.05 s under it (examples/keel.toml as it is);
            relaxed: the same, but relaxed under a light drag (50 1/s, up to 0.3 s) until the
            kinetic energy is below 1e-6 J, as docs/keel_lammps.md's beds;
            poured: settled at the full E and its own time step from the start, under the
            settling drag of 5 1/s only.

Each option takes one value or several (`--rule paper spring` runs both). `run` executes
examples/keel.toml with `--set` overrides for every reading, E and seed asked for, skipping runs
already completed in out/study/, two at a time by default. The E = 1e6 run, which every ratio
divides by (seed by seed), is shared by the two G readings (they coincide there). After each run
`collect` is done: it reads every completed run in out/study/ and merges its summary into
docs/keel_study.csv (one row per reading, E and seed; rows of runs no longer on disk are kept),
which is what is committed. `report` writes docs/reproduction.md from that CSV, with figures in
docs/img/keel/ made from the runs on disk of the reading the report finds closest to the paper.
`peaks` prints, from the runs on disk, the ratio of the peaks of the filtered keel curves (E over
1e6, seed by seed) for several filter widths: the CSV keeps each run's peak at tau = 0.01 s only.
"""
import argparse
import concurrent.futures as cf
import csv
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STUDY = os.path.join(ROOT, "out", "study")
CSV = os.path.join(ROOT, "docs", "keel_study.csv")
EXE = os.environ.get("DEMMAT_EXE", os.path.join(ROOT, "build", "demmat"))
SCENARIO = os.path.join(ROOT, "examples", "keel.toml")

# Table 3's time step for each E.
TIME_STEPS = {1e6: 1e-5, 1e8: 1e-6, 1e11: 2e-7}
G_PRINTED = 0.3e6
AXES = {"rule": ("paper", "spring"), "G": ("printed", "0.3E"),
        "grains": ("radii", "diameters"), "bed": ("stiffened", "relaxed", "poured")}
DEFAULT = {"rule": "paper", "G": "0.3E", "grains": "radii", "bed": "stiffened"}

# The keel starts 1 mm above the bed at 0.1 m/s: its first contact is 0.01 s after the stage
# starts. Means run from just after it; the relative curve from 0.05 s, once the E = 1e6
# reference force has built up (before, the ratio of two small forces is noise).
FIRST_CONTACT = 0.011
RELATIVE_FROM = 0.05
TAU = 0.01  # eq 47's filter width, as the paper's Figs 12-13

FIELDS = ["rule", "G", "grains", "bed", "E", "seed", "particles", "steps", "wall_s",
          "settle_s", "floor_load", "mean_fy", "mean_fx", "std_fx", "max_fy",
          "ratio", "rel_p10", "rel_p50", "rel_p90"]


def e_name(e):
    """1e6 -> '1e6', 1e11 -> '1e11' (Python's '1e+06' is clumsy in a file name)."""
    mantissa, _, exponent = f"{e:e}".partition("e")
    return f"{float(mantissa):g}e{int(exponent)}"


def g_of(reading, e):
    return G_PRINTED if reading["G"] == "printed" else 0.3 * e


def overrides(reading, e, seed):
    """The --set list that turns examples/keel.toml into this reading at this E and seed."""
    dt, g = TIME_STEPS[e], g_of(reading, e)
    s = [f"materials.grain.E={e:g}", f"materials.grain.G={g:g}", f"simulation.dt={dt:g}",
         f"simulation.seed={seed}"]
    if reading["rule"] == "spring":
        s.append("contact.sliding=spring_direction")
    if reading["grains"] == "diameters":
        s += ["particles.0.radius.min=0.0015", "particles.0.radius.max=0.0025",
              "particles.0.count=2000", "particles.0.region.max=[0.25,0.40,0.005]",
              "walls.back.point=[0.0,0.0,0.005]"]
        for name, x in (("keel_left", 0.105), ("keel_right", 0.145)):
            s += [f"walls.{name}.center=[{x},0.53464,0.0025]", f"walls.{name}.v=[0.0,0.0,0.005]"]
    if reading["bed"] == "relaxed":
        s += ["stages.relax.drag=50.0", "stages.relax.duration=0.3"]
    elif reading["bed"] == "poured":
        # No cap (a cap at the full E and G scales nothing), the run's dt, the settling drag
        # throughout: the stiffen and relax stages then only go on settling.
        s += [f"stages.settle.stiffness_cap={e:g}", f"stages.settle.stiffness_cap_G={g:g}",
              f"stages.settle.dt={dt:g}", "stages.stiffen.stiffness_ramp=false",
              "stages.stiffen.drag=5.0", "stages.relax.drag=5.0"]
    if seed != 1:  # figures are drawn from seed 1; the others keep the series only
        s += ["output.vtk_interval=10.0", "output.contacts=false"]
    return s


def bed_tag(reading):
    return f"{reading['rule']}_{reading['grains']}_{reading['bed']}"


def case_tag(reading, e):
    if e == 1e6:  # both G readings give G = 0.3e6 Pa here: one run serves both
        return "E1e6"
    return f"E{e_name(e)}_G{'printed' if reading['G'] == 'printed' else '03E'}"


def run_dir(reading, e, seed):
    return os.path.join(STUDY, bed_tag(reading), f"{case_tag(reading, e)}_s{seed}")


def completed(d):
    try:
        with open(os.path.join(d, "run.json")) as f:
            return json.load(f)["status"] == "completed"
    except (OSError, ValueError, KeyError):
        return False


def run_one(reading, e, seed, extra=()):
    out = run_dir(reading, e, seed)
    cmd = [EXE, "run", SCENARIO, "-q", "-o", out, "--threads", "1"]
    for s in overrides(reading, e, seed) + list(extra):
        cmd += ["--set", s]
    start = time.time()
    res = subprocess.run(cmd, capture_output=True, text=True)
    return reading, e, seed, res.returncode, time.time() - start, res.stderr[-2000:]


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        seeds += list(range(int(lo), int(hi or lo) + 1))
    return seeds


def readings_of(args):
    out = [{}]
    for axis in AXES:
        out = [dict(r, **{axis: v}) for r in out for v in getattr(args, axis)]
    return out


def cmd_run(args):
    if not os.path.exists(EXE):
        sys.exit(f"{EXE} not found: run scripts/setup.sh first")
    todo, seen = [], set()
    for seed in parse_seeds(args.seeds):
        for reading in readings_of(args):
            # the reference first: the ratio of a seed needs it
            for e in sorted(set([1e6] + args.E)):
                d = run_dir(reading, e, seed)
                if d not in seen and not completed(d):
                    seen.add(d)
                    todo.append((reading, e, seed))
    print(f"{len(todo)} runs to do", flush=True)
    for t in todo:
        print(f"  {bed_tag(t[0])} {case_tag(t[0], t[1])} seed {t[2]}", flush=True)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for reading, e, seed, rc, secs, err in pool.map(lambda t: run_one(*t, args.set), todo):
            print(f"{bed_tag(reading)} {case_tag(reading, e)} seed {seed}: exit {rc} in {secs:.0f} s",
                  flush=True)
            if rc != 0:
                print(err, flush=True)
            else:
                collect()


def summarize(reading, e, seed):
    """The CSV row of one completed run (None if it is not on disk)."""
    from plot_keel import keel_summary, relative_curves  # scripts/post
    import numpy as np
    d = run_dir(reading, e, seed)
    if not completed(d):
        return None
    info = json.load(open(os.path.join(d, "run.json")))
    s = keel_summary(d, group="keel", tau=TAU, stage="penetrate", t_from=FIRST_CONTACT)
    row = dict(reading, E=e_name(e), seed=seed, particles=info["derived"]["particles"],
               steps=info["performance"]["steps"], wall_s=f"{info['performance']['wall_time_s']:.1f}")
    if e == 1e6:
        row["G"] = "any"
    settle = [st for st in info["stages"] if st["name"] == "settle"]
    row["settle_s"] = f"{settle[0]['end_s'] - settle[0]['start_s']:.4g}" if settle else ""
    # The bed's prestress as the keel starts: the floor's load over the bed's weight (1 for a
    # bed at rest carried by the floor alone, less where the walls carry some by friction).
    from postio import read_series
    series = read_series(d)
    first = np.argmax(series.stage_mask("penetrate"))
    weight = info["derived"]["total_mass_kg"] * 9.81
    row["floor_load"] = f"{-series['floor_fy'][first] / weight:.4g}"
    for key in ("mean_fy", "mean_fx", "std_fx", "max_fy"):
        row[key] = f"{s[key]:.6g}"
    if e != 1e6:
        ref_dir = run_dir(reading, 1e6, seed)
        if completed(ref_dir):
            ref = keel_summary(ref_dir, group="keel", tau=TAU, stage="penetrate", t_from=FIRST_CONTACT)
            row["ratio"] = f"{s['mean_fy'] / ref['mean_fy']:.6g}"
            grid, (_, rel) = relative_curves([ref, s])
            sel = (grid >= RELATIVE_FROM) & np.isfinite(rel)
            if sel.any():
                for q in (10, 50, 90):
                    row[f"rel_p{q}"] = f"{np.percentile(rel[sel], q):.6g}"
    return row


def peaks_on_disk(reading, e, taus):
    """{tau: [(peak at E, peak at 1e6)]} over the seeds whose runs at E and 1e6 are both on disk:
    the maximum of the filtered F_ky after first contact, as the CSV's max_fy at tau = 0.01 s.
    Empty where no seed has both."""
    from plot_keel import keel_summary  # scripts/post
    seeds = []
    tag = os.path.join(STUDY, bed_tag(reading))
    if os.path.isdir(tag):
        prefix = f"{case_tag(reading, e)}_s"
        seeds = sorted(int(n[len(prefix):]) for n in os.listdir(tag)
                       if n.startswith(prefix) and n[len(prefix):].isdigit())
    seeds = [s for s in seeds if completed(run_dir(reading, e, s)) and completed(run_dir(reading, 1e6, s))]
    out = {}
    for tau in taus:
        out[tau] = [tuple(keel_summary(run_dir(reading, x, s), group="keel", tau=tau, stage="penetrate",
                                       t_from=FIRST_CONTACT)["max_fy"] for x in (e, 1e6)) for s in seeds]
    return out if seeds else {}


def cmd_peaks(args):
    from keel_report import PAPER, mean_ci, ratio_of_means, rom_ci  # scripts/keel_report.py
    lo, hi = PAPER.get(e_name(args.E), (None, None))
    for reading in readings_of(args):
        by_tau = peaks_on_disk(reading, args.E, args.tau)
        if not by_tau:
            print(f"{bed_tag(reading)} {case_tag(reading, args.E)}: no seed with this run and its E = 1e6 run on "
                  f"disk under {STUDY}")
            continue
        print(f"{bed_tag(reading)} {case_tag(reading, args.E)}: peak of the filtered F_ky at E over at 1e6")
        print(f"{'tau (s)':>8} {'seeds':>5}  mean of per-seed ratios ± sd (95 % CI)   ratio of means (95 % CI)"
              + ("   in the paper's range" if lo else ""))
        for tau, pairs in by_tau.items():
            r = [a / b for a, b in pairs]
            rom = ratio_of_means([a for a, _ in pairs], [b for _, b in pairs])
            inside = f"   {sum(lo <= x <= hi for x in r)} of {len(r)}" if lo else ""
            print(f"{tau:>8g} {len(r):>5}  {mean_ci(r):<40} {rom_ci(rom):<25}{inside}")
            print(f"{'':>14} per seed: {', '.join(f'{x:.3f}' for x in r)}")


def read_csv(path=None):
    path = path or CSV
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def row_key(row):
    return (row["rule"], row["G"], row["grains"], row["bed"], row["E"], str(row["seed"]))


def collect():
    """Merges every completed run on disk into docs/keel_study.csv (atomically)."""
    rows = {row_key(r): r for r in read_csv()}
    if os.path.isdir(STUDY):
        for tag in sorted(os.listdir(STUDY)):
            parts = tag.split("_")
            if len(parts) != 3:
                continue
            rule, grains, bed = parts
            for name in sorted(os.listdir(os.path.join(STUDY, tag))):
                case, _, seed = name.rpartition("_s")
                e = float(case.split("_")[0][1:])
                g = "printed" if case.endswith("_Gprinted") else "0.3E"
                reading = {"rule": rule, "G": g, "grains": grains, "bed": bed}
                known = rows.get((rule, "any" if e == 1e6 else g, grains, bed, e_name(e), seed))
                if known and (e == 1e6 or known.get("ratio")):
                    continue  # runs are never redone in place: its row is final
                row = summarize(reading, e, int(seed))
                if row:
                    rows[row_key(row)] = row
    order = {axis: {v: i for i, v in enumerate(vals)} for axis, vals in AXES.items()}
    order["G"]["any"] = -1

    def sort_key(r):
        return (*(order[a][r[a]] for a in AXES), float(r["E"]), int(r["seed"]))
    tmp = CSV + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in sorted(rows.values(), key=sort_key):
            w.writerow({k: r.get(k, "") for k in FIELDS})
    os.replace(tmp, CSV)
    return list(rows.values())


def main():
    global STUDY, CSV
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--study", default=STUDY, help="where the runs go (default out/study)")
    ap.add_argument("--csv", default=CSV, help="the summary table (default docs/keel_study.csv)")
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run the readings asked for")
    for axis, values in AXES.items():
        r.add_argument(f"--{axis}", nargs="+", choices=values, default=[DEFAULT[axis]])
    r.add_argument("--E", nargs="+", type=float, default=[1e6, 1e8], choices=sorted(TIME_STEPS))
    r.add_argument("--seeds", default="1-5", help="e.g. 1-5 or 1,3,6-8")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a further override for every run (a smoke test's shorter run)")
    sub.add_parser("collect", help="merge the completed runs into docs/keel_study.csv")
    rep = sub.add_parser("report", help="write docs/reproduction.md from docs/keel_study.csv")
    rep.add_argument("--out", help="write here instead of docs/reproduction.md")
    rep.add_argument("--no-figures", action="store_true", help="tables only (no plots, no example runs)")
    pk = sub.add_parser("peaks", help="the peak ratio at several filter widths, from the runs on disk")
    for axis, values in AXES.items():
        pk.add_argument(f"--{axis}", nargs="+", choices=values, default=[DEFAULT[axis]])
    pk.add_argument("--E", type=float, default=1e8, choices=[e for e in sorted(TIME_STEPS) if e != 1e6])
    pk.add_argument("--tau", nargs="+", type=float, default=[0.005, 0.01, 0.02, 0.05],
                    help="filter widths (s); 0.01 is the paper's and the CSV's")
    args = ap.parse_args()
    STUDY, CSV = os.path.abspath(args.study), os.path.abspath(args.csv)
    if args.cmd == "run":
        cmd_run(args)
    elif args.cmd == "collect":
        print(f"{len(collect())} rows in {CSV}")
    elif args.cmd == "peaks":
        cmd_peaks(args)
    else:
        from keel_report import write_report  # scripts/keel_report.py
        write_report(ROOT, sys.modules[__name__], out_path=args.out, with_figures=not args.no_figures)


if __name__ == "__main__":
    sys.path.insert(0, HERE)
    sys.path.insert(0, os.path.join(HERE, "post"))
    main()
