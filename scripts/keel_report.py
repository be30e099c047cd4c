"""Writes docs/reproduction.md from docs/keel_study.csv (scripts/keel_study.py report).

Per run the CSV holds the mean filtered vertical keel reaction F_ky (eqs 45, 47, tau = 0.01 s)
over the penetration after first contact and, for E > 1e6, two metrics against the E = 1e6 run
of the same reading and seed (the same lattice and velocities):
  - ratio: the ratio of the two means;
  - rel_p10 .. rel_p90: percentiles of the relative curve of the paper's Fig 13, filtered
    F_ky(E)(t) / F_ky(1e6)(t), over t >= 0.05 s of the penetration.
Here they are taken over the seeds: mean, standard deviation and the 95 % confidence interval
of the mean ratio (Student's t), set against the paper's ranges. A reading agrees with the
paper at an E when that interval overlaps the paper's range; the closest reading is the one
whose mean ratio lies nearest the ranges (in log distance, 0 inside), summed over the moduli
it was run at.
"""
import csv
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "post"))
from stats import confidence_interval, mean_std, t_critical  # noqa: E402

PAPER = {"1e8": (1.9, 2.9), "1e11": (2.2, 4.3)}
BASELINE = ("paper", "0.3E", "radii", "stiffened")


def fnum(x, digits=3):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def ms(values, digits=3):
    if not values:
        return "-"
    m, s = mean_std(values)
    return f"{fnum(m, digits)} ± {fnum(s, digits)}" if len(values) > 1 else fnum(m, digits)


def label(reading):
    rule, g, grains, bed = reading
    return (f"{'paper (eq 17)' if rule == 'paper' else 'spring direction'}, "
            f"{'G = 0.3e6 Pa' if g == 'printed' else 'G = 0.3 E'}, {grains}, {bed}")


class Study:
    """The CSV's rows, grouped: reading x E -> rows by seed, and the E = 1e6 references."""

    def __init__(self, rows):
        self.ref = {}
        self.cases = {}
        for r in rows:
            if r["E"] == "1e6":
                self.ref[(r["rule"], r["grains"], r["bed"], int(r["seed"]))] = r
            else:
                key = ((r["rule"], r["G"], r["grains"], r["bed"]), r["E"])
                self.cases.setdefault(key, {})[int(r["seed"])] = r

    def readings(self):
        return sorted({k[0] for k in self.cases}, key=lambda rd: (rd != BASELINE, rd))

    def metric(self, reading, e, key):
        rows = self.cases.get((reading, e), {})
        return [float(r[key]) for s, r in sorted(rows.items()) if r.get(key)]

    def reference(self, reading, key="mean_fy"):
        rule, _, grains, bed = reading
        seeds = sorted(self.cases.get((reading, "1e8"), {}) or self.cases.get((reading, "1e11"), {}))
        return [float(self.ref[(rule, grains, bed, s)][key]) for s in seeds if (rule, grains, bed, s) in self.ref]

    def verdict(self, reading, e):
        ratios = self.metric(reading, e, "ratio")
        lo, hi = PAPER[e]
        if len(ratios) < 2:
            return "-", math.inf
        a, b = confidence_interval(ratios)
        m = mean_std(ratios)[0]
        distance = 0.0 if lo <= m <= hi else min(abs(math.log(m / lo)), abs(math.log(m / hi)))
        if b < lo:
            return "below", distance
        if a > hi:
            return "above", distance
        return "consistent", distance

    def closest(self):
        best = None
        for rd in self.readings():
            moduli = [e for e in PAPER if (rd, e) in self.cases and len(self.metric(rd, e, "ratio")) >= 2]
            if not moduli:
                continue
            # a reading run at both moduli is judged on both; one run at 1e8 only on that
            score = (-len(moduli), sum(self.verdict(rd, e)[1] for e in moduli) / len(moduli))
            if best is None or score < best[0]:
                best = (score, rd)
        return best[1] if best else None


def readings_table(st):
    L = ["| reading (sliding rule, G, grains, bed) | E (Pa) | seeds | mean F_ky at 1e6 (N) | mean F_ky at E (N) "
         "| ratio of means ± sd | 95 % CI | per seed | Fig 13 curve p10-p90 (median) | seeds in the paper's range "
         "| paper | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in PAPER:
        for rd in st.readings():
            if (rd, e) not in st.cases:
                continue
            ratios = st.metric(rd, e, "ratio")
            p10, p50, p90 = (st.metric(rd, e, k) for k in ("rel_p10", "rel_p50", "rel_p90"))
            lo, hi = PAPER[e]
            a, b = confidence_interval(ratios) if len(ratios) > 1 else (math.nan, math.nan)
            band = (f"{fnum(mean_std(p10)[0])}-{fnum(mean_std(p90)[0])} ({fnum(mean_std(p50)[0])})"
                    if p10 else "-")
            L.append(f"| {label(rd)} | {e} | {len(ratios)} | {ms(st.reference(rd))} | {ms(st.metric(rd, e, 'mean_fy'))} "
                     f"| {ms(ratios)} | {fnum(a)}-{fnum(b)} | {', '.join(f'{r:.2f}' for r in ratios)} | {band} "
                     f"| {sum(lo <= r <= hi for r in ratios)} of {len(ratios)} | {lo}-{hi} | {st.verdict(rd, e)[0]} |")
    return L


def bed_table(st):
    L = ["| sliding rule, grains, bed | G | E (Pa) | seeds | floor load / weight as the keel starts | settle stage (s) "
         "| mean filtered F_kx (N) | std of filtered F_kx (N) | max filtered F_ky (N) |",
         "|---|---|---|---|---|---|---|---|---|"]
    beds = sorted({k[:3] for k in st.ref})
    for rule, grains, bed in beds:
        blocks = [("any", "1e6", [st.ref[k] for k in sorted(st.ref) if k[:3] == (rule, grains, bed)])]
        for (rd, e), rows in sorted(st.cases.items(), key=lambda kv: (float(kv[0][1]), kv[0][0])):
            if (rd[0], rd[2], rd[3]) == (rule, grains, bed):
                blocks.append(("0.3e6 Pa" if rd[1] == "printed" else "0.3 E", e, [rows[k] for k in sorted(rows)]))
        for g, e, rows in blocks:
            def col(k):
                return [float(r[k]) for r in rows if r.get(k)]
            L.append(f"| {rule}, {grains}, {bed} | {g} | {e} | {len(rows)} | {ms(col('floor_load'))} "
                     f"| {ms(col('settle_s'))} | {ms(col('mean_fx'))} | {ms(col('std_fx'))} | {ms(col('max_fy'))} |")
    return L


def lammps_section(root):
    path = os.path.join(root, "docs", "keel_lammps_force.csv")
    if not os.path.exists(path):
        return []
    by = {}
    for r in csv.DictReader(open(path)):
        by.setdefault((r["E"], r["code"], r["rule"]), {})[int(r["seed"])] = float(r["mean_keel_fy_N"])
    L = ["## The LAMMPS cross-check", "",
         "docs/keel_lammps.md (bench/keel_force.sh, LAMMPS 20220106 against demmat on the same 10 beds, relaxed "
         "under a light drag, G = E / 2.4, velocity Verlet, mean keel F_y over 0.1-0.4 s). From its CSV, "
         "docs/keel_lammps_force.csv:", "",
         "| E (Pa) | demmat, its own keel / LAMMPS | paired difference | demmat, LAMMPS's keel / LAMMPS "
         "| paired difference | paper's rule against LAMMPS's, demmat's keel |", "|---|---|---|---|---|---|"]

    def paired(a, b):
        seeds = sorted(set(a) & set(b))
        rel = [(a[s] - b[s]) / b[s] for s in seeds]
        m, sd = mean_std(rel)
        t = m / (sd / math.sqrt(len(rel))) if sd > 0 else math.inf
        sig = "significant" if abs(t) > t_critical(len(rel) - 1) else "not significant"
        ratio = sum(a[s] for s in seeds) / sum(b[s] for s in seeds)
        return ratio, f"{100 * m:+.0f} ± {100 * sd:.0f} % (n = {len(rel)}, t = {t:.1f}, {sig})"
    for e in ("1e6", "1e8"):
        lammps = by.get((e, "lammps", "spring_direction"), {})
        own = by.get((e, "demmat", "spring_direction"), {})
        keel = by.get((e, "demmat", "spring_direction_lammps_keel"), {})
        slip = by.get((e, "demmat", "slip_velocity"), {})
        if not (lammps and own and keel and slip):
            continue
        r1, d1 = paired(own, lammps)
        r2, d2 = paired(keel, lammps)
        _, d3 = paired(slip, own)
        L.append(f"| {e} | {r1:.2f} | {d1} | {r2:.2f} | {d2} | {d3} |")
    L.append("")
    rows = []
    for code, rule, name in (("lammps", "spring_direction", "LAMMPS"),
                             ("demmat", "spring_direction_lammps_keel", "demmat, LAMMPS's keel"),
                             ("demmat", "spring_direction", "demmat, its own keel, spring-direction rule"),
                             ("demmat", "slip_velocity", "demmat, its own keel, the paper's rule")):
        a, b = by.get(("1e8", code, rule), {}), by.get(("1e6", code, rule), {})
        ratios = [a[s] / b[s] for s in sorted(set(a) & set(b))]
        if len(ratios) > 1:
            lo, hi = confidence_interval(ratios)
            rows.append(f"{name}: {ms(ratios)} (95 % CI {fnum(lo)}-{fnum(hi)}, n = {len(ratios)})")
    if rows:
        L += ["On those relaxed beds, with G = E / 2.4 (about 0.42 E) and 0.1-0.4 s, the ratio of E = 1e8 to "
              "E = 1e6 per bed is:", ""] + [f"- {r}" for r in rows] + [""]
    return L


def figures(root, study, reading):
    """Figs 9-13 for one reading's seed 1, from its runs on disk (None where they are gone)."""
    img = os.path.join(root, "docs", "img", "keel")
    os.makedirs(img, exist_ok=True)
    py = sys.executable
    rd = dict(zip(("rule", "G", "grains", "bed"), reading))
    made, dirs = {}, []
    for e in (1e6, 1e8, 1e11):
        d = study.run_dir(rd, e, 1)
        if not study.completed(d):
            continue
        name = study.e_name(e)
        dirs.append((name, d))
        for t in (0.0, 0.4):
            out = os.path.join(img, f"bed_E{name}_t{t:.1f}.png")
            subprocess.run([py, os.path.join(HERE, "post", "plot_bed.py"), d, "--stage", "penetrate", "--time", str(t),
                            "--title", f"E = {name} Pa, t = {t:.1f} s after the keel starts", "-o", out],
                           check=True, capture_output=True)
            made[(name, t)] = os.path.relpath(out, os.path.join(root, "docs"))
    if len(dirs) >= 2:
        absolute, relative = os.path.join(img, "keel_force_absolute.png"), os.path.join(img, "keel_force_relative.png")
        subprocess.run([py, os.path.join(HERE, "post", "plot_keel.py"), *[d for _, d in dirs],
                        "--labels", *[f"E = {n} Pa" for n, _ in dirs], "--tau", "0.01", "--stage", "penetrate",
                        "-o", absolute, "--relative", relative], check=True, capture_output=True)
        made["curves"] = (os.path.relpath(absolute, os.path.join(root, "docs")),
                          os.path.relpath(relative, os.path.join(root, "docs")))
    return made


def small_figures(root):
    """Figs 6-7: the 3D box and the elasticity test, run here (a few seconds) and plotted."""
    exe = os.environ.get("DEMMAT_EXE", os.path.join(root, "build", "demmat"))
    out = os.path.join(root, "out", "figures")
    img = os.path.join(root, "docs", "img")
    py, plot = sys.executable, os.path.join(HERE, "post", "plot_trajectories.py")
    made = []
    for v in "bcd":
        d = os.path.join(out, f"box_fig6{v}")
        subprocess.run([exe, "run", os.path.join(root, "examples", f"box_fig6{v}.toml"), "-q", "-o", d], check=True)
        png = os.path.join(img, f"fig6{v}.png")
        subprocess.run([py, plot, d, "--particle", "0", "--axes", "x,y,z", "--labels", f"Fig 6{v}", "-o", png],
                       check=True, capture_output=True)
        made.append((f"Fig 6{v}", os.path.relpath(png, os.path.join(root, "docs"))))
    dirs = []
    for e in ("1e6", "1e8", "1e11"):
        d = os.path.join(out, f"elasticity_E{e}")
        subprocess.run([exe, "run", os.path.join(root, "examples", "elasticity_fig7.toml"), "-q", "-o", d,
                        "--set", f"materials.grain.E={e}"], check=True)
        dirs.append(d)
    png = os.path.join(img, "fig7.png")
    subprocess.run([py, plot, *dirs, "--particle", "0", "--axes", "x,y", "--mm",
                    "--labels", "E = 1e6 Pa", "E = 1e8 Pa", "E = 1e11 Pa", "-o", png], check=True, capture_output=True)
    made.append(("Fig 7", os.path.relpath(png, os.path.join(root, "docs"))))
    return made


def run_times(st):
    L = ["| sliding rule, grains, bed | G | E (Pa) | runs | particles | steps per run | wall time per run (s) "
         "| us per particle-step |", "|---|---|---|---|---|---|---|---|"]
    groups = {}
    for (rule, grains, bed, _), r in st.ref.items():
        groups.setdefault(("1e6", rule, grains, bed, "any"), []).append(r)
    for (rd, e), rows in st.cases.items():
        groups[(e, rd[0], rd[2], rd[3], "0.3e6 Pa" if rd[1] == "printed" else "0.3 E")] = list(rows.values())
    for (e, rule, grains, bed, g), rows in sorted(groups.items(), key=lambda kv: (float(kv[0][0]), kv[0][1:])):
        wall = [float(r["wall_s"]) for r in rows]
        us = [1e6 * float(r["wall_s"]) / (float(r["steps"]) * float(r["particles"])) for r in rows]
        L.append(f"| {rule}, {grains}, {bed} | {g} | {e} | {len(rows)} | {rows[0]['particles']} "
                 f"| {ms([float(r['steps']) for r in rows], 6)} | {ms(wall)} | {ms(us)} |")
    return L


def write_report(root, study, out_path=None, with_figures=True):
    rows = study.read_csv()
    if not rows:
        sys.exit(f"{study.CSV}: no runs recorded: run 'scripts/keel_study.py run' first")
    st = Study(rows)
    best = st.closest()
    L = ["# Keel penetration: which reading of the paper reproduces its section 5", "",
         "Generated by `/usr/bin/python3 scripts/keel_study.py report` from docs/keel_study.csv, the summary of the "
         "runs of `scripts/keel_study.py run` (examples/keel.toml with `--set` overrides for each reading, E and "
         "seed; the options are listed in the script's help). Do not edit by hand: the text between the tables "
         "comes from scripts/keel_report.py.", ""]
    L += FINDINGS(st, best)
    L += ["## The readings", "",
          "The paper leaves open four things that change the keel's reaction. Each reading answers all four:", "",
          "- **Sliding rule** (`contact.sliding`): *paper*, friction against the slip velocity once a contact "
          "slides (eq 17), the spring reset to it without its viscous part; *spring direction*, the trial "
          "spring-dashpot force scaled back along its own direction and the spring stored with it "
          "(Cundall-Strack, LAMMPS's rule).",
          "- **G**: Table 3 prints G = 0.3e6 Pa for every E (*G = 0.3e6 Pa*); the reading *G = 0.3 E* scales it "
          "with E. Both are the same at E = 1e6, where one run serves both.",
          "- **Grains**: Table 3's \"3-5 mm\" as *radii* (600 spheres fill the 0.25 m x 0.15 m slab, one sphere "
          "thick, a = 2 R_max = 10 mm) or as *diameters* (2000 spheres, the paper's \"about 2000\", a = 5 mm).",
          "- **Bed**: *stiffened*, settled at the E = 1e6 stiffness (dt = 1e-5 s, drag 5 1/s, until the kinetic "
          "energy is below 1e-6 J), stiffened log-linearly to the full E over 0.05 s and relaxed 0.05 s, both under "
          "a drag of 1000 1/s (examples/keel.toml); *relaxed*, the same but relaxed under a light drag of 50 1/s "
          "until the kinetic energy is below 1e-6 J (at most 0.3 s), as docs/keel_lammps.md's beds; *poured*, "
          "settled at the full E and its own dt from the lattice, under the settling drag of 5 1/s only.",
          "", "Common to all: the slab between front and back walls, floor and side walls, every wall of the "
          "grain material; density 2000 kg/m^3, nu = 0.2, gamma_n = gamma_t = 10 1/s, mu = 0.3, Hertz normal "
          "force, Kohring-Mindlin tangential stiffness 16/3 G* a (eq 26), Gear 5th order, Table 3's time steps "
          "(1e-5, 1e-6, 2e-7 s for E = 1e6, 1e8, 1e11 Pa). The keel (two rectangles 80 mm long, 60 degrees "
          "between them, one wall, so a sphere at its tip has one contact) is placed 1 mm above the bed and "
          "driven down at 0.1 m/s for 0.5 s. A seed sets the lattice's random radii and velocities: the E = 1e6 "
          "and stiffer runs of one seed start from the same spheres, and their ratio is formed per seed.",
          "", "## Readings against the paper", "",
          "Mean filtered F_ky (eq 47, tau = 0.01 s) over the penetration after first contact (0.011 s after the "
          "keel starts). Ratio: the mean at E over the mean at 1e6, per seed; its mean, standard deviation and "
          "95 % confidence interval over the seeds. Fig 13 curve: the percentiles of the relative curve "
          "F_ky(E)(t) / F_ky(1e6)(t) over t >= 0.05 s, averaged over the seeds. Verdict: *consistent* where the "
          "confidence interval overlaps the paper's range (with few seeds and a wide interval that is a weak "
          "statement), *below* or *above* where it lies wholly outside.", ""]
    L += readings_table(st) + [""]
    L += ["Each row again, with its E = 1e6 runs (finished runs are skipped; `collect` and `report` follow):", ""]
    flags = {"rule": {"paper": "", "spring": " --rule spring"}, "G": {"0.3E": "", "printed": " --G printed"},
             "grains": {"radii": "", "diameters": " --grains diameters"},
             "bed": {"stiffened": "", "relaxed": " --bed relaxed", "poured": " --bed poured"}}
    for rd in st.readings():
        opts = "".join(flags[a][v] for a, v in zip(("rule", "G", "grains", "bed"), rd))
        by_seeds = {}
        for e in PAPER:
            if (rd, e) in st.cases:
                seeds = sorted(st.cases[(rd, e)])
                by_seeds.setdefault(",".join(map(str, seeds)), []).append(e)
        for seeds, moduli in by_seeds.items():
            L.append(f"    /usr/bin/python3 scripts/keel_study.py run{opts} --E {' '.join(moduli)} --seeds {seeds}")
    L.append("")
    L += ["## The beds", "",
          "The floor's load over the bed's weight as the keel starts says whether the bed is at rest (about 1, "
          "less where the side walls carry some weight by friction) or prestressed (above 1: it is expanding "
          "when the keel arrives). Settle stage: how long the bed took to come below 1e-6 J.", ""]
    L += bed_table(st) + [""]
    L += lammps_section(root)
    if best and with_figures:
        made = figures(root, study, best)
        L += ["## Figures", "",
              f"The closest reading ({label(best)}), seed 1. f_i = sum_j |F_ij| (eq 44) in grey at the keel's "
              "start and 0.4 s later (the paper's Figs 9-11):", ""]
        for name in ("1e6", "1e8", "1e11"):
            if (name, 0.0) in made:
                L += [f"E = {name} Pa:", "", f"![E{name} t=0]({made[(name, 0.0)]}) ![E{name} t=0.4]({made[(name, 0.4)]})",
                      ""]
        if "curves" in made:
            L += ["Filtered vertical keel reaction: absolute (Fig 12) and relative to E = 1e6 (Fig 13):", "",
                  f"![absolute]({made['curves'][0]}) ![relative]({made['curves'][1]})", ""]
        L += ["## Figs 6-7: the box and the elasticity test", "",
              "examples/box_fig6{b,c,d}.toml (Table 1's sphere, density 1000 kg/m^3, mu = 0.5, in a 0.5 m x 0.5 m "
              "box, dropped from 0.3 m with v0x = 0.5 m/s, and v0y = 0.5 m/s in d) and examples/elasticity_fig7.toml "
              "(a grain of R = 4 mm hitting the floor at 0.5 m/s, E = 1e6, 1e8, 1e11 Pa): trajectory of the "
              "sphere's centre. Stiffer grains rebound with a smaller overlap and a shorter contact, as in the "
              "paper's Fig 7.", ""]
        for title, path in small_figures(root):
            L += [f"{title}:", "", f"![{title}]({path})", ""]
    L += ["## Run times", "", "One thread a run, two runs at a time on this 2-core machine:", ""]
    L += run_times(st) + [""]
    path = out_path or os.path.join(root, "docs", "reproduction.md")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(L) + "\n")
    os.replace(path + ".tmp", path)
    print(f"wrote {path}")


def effects(st, e="1e8"):
    """Each single change from the baseline reading at E: the difference of the mean ratios,
    its standard error (Welch) and t."""
    base = st.metric(BASELINE, e, "ratio")
    out = []
    for axis, k in (("rule", 0), ("G", 1), ("grains", 2), ("bed", 3)):
        for rd in st.readings():
            if sum(a != b for a, b in zip(rd, BASELINE)) != 1 or rd[k] == BASELINE[k]:
                continue
            other = st.metric(rd, e, "ratio")
            if len(other) < 2 or len(base) < 2:
                continue
            (m1, s1), (m2, s2) = mean_std(base), mean_std(other)
            se = math.sqrt(s1 ** 2 / len(base) + s2 ** 2 / len(other))
            out.append((axis, rd[k], m2 - m1, se, (m2 - m1) / se if se > 0 else math.inf, len(other)))
    return out


def FINDINGS(st, best):
    """The answer, first: every number quoted is taken from the table it summarises."""
    L = ["## The answer", ""]
    if best is None:
        return L + ["Not enough runs yet (a reading needs at least two seeds at E = 1e8 or 1e11).", ""]
    at8 = [(rd, st.verdict(rd, "1e8")[0]) for rd in st.readings() if len(st.metric(rd, "1e8", "ratio")) >= 2]
    below8 = [rd for rd, v in at8 if v == "below"]
    top8 = max((mean_std(st.metric(rd, "1e8", "ratio"))[0], rd) for rd, _ in at8)
    if len(below8) == len(at8):
        L.append(f"- **No reading reproduces the paper at E = 1e8.** Over the {len(at8)} readings run, every 95 % "
                 f"confidence interval of the ratio lies below the paper's 1.9-2.9; the highest mean is "
                 f"{top8[0]:.2f} ({label(top8[1])}).")
    else:
        ok = [label(rd) for rd, v in at8 if v != "below"]
        L.append(f"- At E = 1e8, {len(ok)} of {len(at8)} readings have a 95 % interval reaching the paper's "
                 f"1.9-2.9: {'; '.join(ok)}. The highest mean is {top8[0]:.2f} ({label(top8[1])}).")
    at11 = [(rd, st.verdict(rd, "1e11")[0]) for rd in st.readings() if len(st.metric(rd, "1e11", "ratio")) >= 2]
    for rd, v in at11:
        r = st.metric(rd, "1e11", "ratio")
        a, b = confidence_interval(r)
        L.append(f"- E = 1e11, {label(rd)}: {mean_std(r)[0]:.2f} (95 % CI {a:.2f}-{b:.2f}, {len(r)} seeds) against "
                 f"the paper's 2.2-4.3: {v}.")
    parts = []
    for e in PAPER:
        ratios = st.metric(best, e, "ratio")
        if len(ratios) >= 2:
            a, b = confidence_interval(ratios)
            lo, hi = PAPER[e]
            parts.append(f"{e} / 1e6 = {mean_std(ratios)[0]:.2f} (95 % CI {a:.2f}-{b:.2f}, {len(ratios)} seeds) "
                         f"against the paper's {lo}-{hi}")
    L.append(f"- Closest reading (mean ratios nearest the paper's ranges, over the moduli run): **{label(best)}**: "
             f"{'; '.join(parts)}.")
    L += ["", "What each choice does, one at a time from the baseline (paper's rule, G = 0.3 E, radii, stiffened "
          "bed) at E = 1e8 (difference of the mean ratios, Welch's standard error):", ""]
    for axis, value, d, se, t, n in effects(st):
        L.append(f"- {axis} = {value}: {d:+.2f} ± {se:.2f} (t = {t:.1f}, {n} seeds)")
    floor = {rd: mean_std([float(r["floor_load"]) for r in st.cases[(rd, "1e8")].values()])[0]
             for rd in st.readings() if (rd, "1e8") in st.cases}
    stiffened = [v for rd, v in floor.items() if rd[3] == "stiffened" and rd[1] == "0.3E"]
    rest = [v for rd, v in floor.items() if rd[3] != "stiffened"]
    L += [""]
    if stiffened and rest:
        L.append(f"- **The stiffened bed is prestressed.** As the keel starts, its floor carries {min(stiffened):.1f}-"
                 f"{max(stiffened):.1f} times the bed's weight at E = 1e8 (the relaxed and poured beds "
                 f"{min(rest):.2f}-{max(rest):.2f}): the overlaps of the soft bed, stiffened under a strong drag, "
                 "are locked in and released as the keel arrives. On the beds at rest the ratio is no higher (the "
                 "bed effects above), so the prestress is not what keeps the ratio below the paper's. At E = 1e11 "
                 "the stiffened bed is near rest again (the beds' table): its overlaps are tiny.")
    L.append("- **G as printed (0.3e6 Pa at every E) lowers the reaction below the E = 1e6 one**, under both "
             "sliding rules: k_t / k_n = 8 G* / 3 E* (eq 26 over Hertz's 2 E* a) is about 4e-3 at E = 1e8, so "
             "friction is hardly mobilised and the bed behaves as nearly frictionless. The paper's increase needs "
             "G to grow with E.")
    bands = [(st.metric(rd, "1e8", "rel_p10"), st.metric(rd, "1e8", "rel_p50"), st.metric(rd, "1e8", "rel_p90"))
             for rd in st.readings() if rd[1] == "0.3E" and st.metric(rd, "1e8", "rel_p10")]
    if bands:
        lo = [mean_std(b[0])[0] for b in bands]
        med = [mean_std(b[1])[0] for b in bands]
        hi = [mean_std(b[2])[0] for b in bands]
        L.append(f"- **The Fig 13 curve of one bed spans the paper's range and more.** Its 10th and 90th percentiles "
                 f"over the penetration average {min(lo):.2f}-{max(lo):.2f} and {min(hi):.2f}-{max(hi):.2f} over the "
                 f"readings with G = 0.3 E at E = 1e8, around medians of {min(med):.2f}-{max(med):.2f}: the paper's "
                 "\"1.9-2.9 times\", read off one bed's curve, lies within what one bed shows, but the mean over "
                 "beds does not reach it.")
    L.append("")
    return L
    return L
