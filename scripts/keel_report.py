"""Writes docs/reproduction.md from docs/keel_study.csv (scripts/keel_study.py report).

Per run the CSV holds the mean and the maximum of the filtered vertical keel reaction F_ky
(eqs 45, 47, tau = 0.01 s) over the penetration after first contact and, for E > 1e6, two
metrics against the E = 1e6 run of the same reading and seed (the same lattice and velocities):
  - ratio: the ratio of the two means;
  - rel_p10 .. rel_p90: percentiles of the relative curve of the paper's Fig 13, filtered
    F_ky(E)(t) / F_ky(1e6)(t), over t >= 0.05 s of the penetration.
Here they are taken over the seeds, for two quantities of a run, its mean filtered F_ky and its
peak (the maximum of the filtered curve):
  - the mean of the per-seed ratios, its standard deviation and the 95 % confidence interval of
    that mean (Student's t over the seeds);
  - the ratio of the means over the seeds, sum(at E) / sum(at 1e6), with a 95 % interval from
    the linearised (delta-method) ratio estimator, Student's t over the seeds (ratio_of_means).
A reading agrees with the paper at an E when the interval of the mean of its per-seed ratios
overlaps the paper's range; the closest reading is the one whose mean of per-seed ratios lies
nearest the ranges (in log distance, 0 inside), averaged over the moduli it was run at.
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
# What a ratio is of, by the CSV's column: a run's mean filtered F_ky, or its peak.
METRICS = {"mean": "mean_fy", "peak": "max_fy"}
METRIC_NAMES = {"mean": "mean filtered F_ky", "peak": "peak of the filtered F_ky"}


def fnum(x, digits=3):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def ms(values, digits=3):
    if not values:
        return "-"
    m, s = mean_std(values)
    return f"{fnum(m, digits)} ± {fnum(s, digits)}" if len(values) > 1 else fnum(m, digits)


def ratio_of_means(a, b):
    """sum(a) / sum(b) over paired seeds and its 95 % interval: (R, lo, hi).

    The interval is the linearised (delta-method) one of the ratio estimator: Student's t over
    the n - 1 degrees of freedom of the residuals a_i - R b_i, whose standard error over
    sqrt(n) mean(b) is R's. It is the ratio the paper's Figs 12-13 compare (one mean force
    over another), where the mean of per-seed ratios is pulled up by the seeds whose reference
    is small (E[a / b] > E[a] / E[b] when b scatters) and gains nothing from the pairing when a
    and b are uncorrelated. NaN bounds with fewer than two seeds."""
    a, b = [float(x) for x in a], [float(x) for x in b]
    if not a or len(a) != len(b) or sum(b) == 0:
        return math.nan, math.nan, math.nan
    r = sum(a) / sum(b)
    if len(a) < 2:
        return r, math.nan, math.nan
    residuals = [x - r * y for x, y in zip(a, b)]
    half = t_critical(len(a) - 1) * mean_std(residuals)[1] / (math.sqrt(len(a)) * sum(b) / len(b))
    return r, r - half, r + half


def correlation(a, b):
    """Pearson's r of paired samples (NaN where undefined)."""
    if len(a) < 2 or len(a) != len(b):
        return math.nan
    (ma, sa), (mb, sb) = mean_std(a), mean_std(b)
    if not sa > 0 or not sb > 0:
        return math.nan
    return sum((x - ma) * (y - mb) for x, y in zip(a, b)) / ((len(a) - 1) * sa * sb)


def span(lo, hi, fmt=fnum):
    """An interval as 'lo-hi', or 'lo to hi' where lo is negative (a dash would read as a sign)."""
    return f"{fmt(lo)} to {fmt(hi)}" if lo < 0 else f"{fmt(lo)}-{fmt(hi)}"


def f2(x):
    return f"{x:.2f}"


def mean_ci(values):
    """'mean ± sd (lo-hi)' with the t interval of the mean, or '-'."""
    if len(values) < 2:
        return ms(values)
    lo, hi = confidence_interval(values)
    return f"{ms(values)} ({span(lo, hi)})"


def rom_ci(r):
    """A ratio_of_means() triple as 'R (lo-hi)'."""
    return fnum(r[0]) if math.isnan(r[1]) else f"{fnum(r[0])} ({span(r[1], r[2])})"


def in_range(values, e):
    lo, hi = PAPER[e]
    return sum(lo <= v <= hi for v in values)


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

    def pairs(self, reading, e, key):
        """[(key's value at E, at 1e6)] over the seeds run at both, in seed order."""
        rule, _, grains, bed = reading
        out = []
        for s, r in sorted(self.cases.get((reading, e), {}).items()):
            ref = self.ref.get((rule, grains, bed, s))
            if ref is not None and r.get(key) and ref.get(key):
                out.append((float(r[key]), float(ref[key])))
        return out

    def reference(self, reading, e, key="mean_fy"):
        """The E = 1e6 values of the seeds run at E (the seeds its ratios are formed over)."""
        return [b for _, b in self.pairs(reading, e, key)]

    def ratios(self, reading, e, metric="mean"):
        """Per-seed ratios to E = 1e6. 'mean': the CSV's ratio column (formed by collect from
        the means at full precision); 'peak': the maximum filtered F_ky at E over the one at
        1e6."""
        if metric == "mean":
            return self.metric(reading, e, "ratio")
        return [a / b for a, b in self.pairs(reading, e, METRICS[metric])]

    def of_means(self, reading, e, metric="mean"):
        """ratio_of_means() of the metric over the seeds run at E and at 1e6."""
        p = self.pairs(reading, e, METRICS[metric])
        return ratio_of_means([a for a, _ in p], [b for _, b in p])

    def verdict(self, reading, e, metric="mean"):
        ratios = self.ratios(reading, e, metric)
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

    def closest(self, metric="mean", with_score=False):
        """The reading whose mean of per-seed ratios lies nearest the paper's ranges (log distance,
        averaged over the moduli run; more moduli first); with_score: (reading, distance)."""
        best = None
        for rd in self.readings():
            moduli = [e for e in PAPER if (rd, e) in self.cases and len(self.ratios(rd, e, metric)) >= 2]
            if not moduli:
                continue
            # a reading run at both moduli is judged on both; one run at 1e8 only on that
            score = (-len(moduli), sum(self.verdict(rd, e, metric)[1] for e in moduli) / len(moduli))
            if best is None or score < best[0]:
                best = (score, rd)
        if with_score:
            return (best[1], best[0][1]) if best else (None, math.inf)
        return best[1] if best else None


def readings_table(st):
    L = ["| reading (sliding rule, G, grains, bed) | E (Pa) | seeds | mean F_ky at 1e6 (N) | mean F_ky at E (N) "
         "| mean of per-seed ratios ± sd (95 % CI) | ratio of means (95 % CI) | per seed | seeds in the paper's range "
         "| Fig 13 curve p10-p90 (median) | peak ratio: mean of per-seed ratios ± sd (95 % CI) "
         "| peak ratio: ratio of mean peaks (95 % CI) | peak ratio per seed | peaks: seeds in the paper's range "
         "| paper | verdict: means / peaks |", "|" + "---|" * 16]
    for e in PAPER:
        for rd in st.readings():
            if (rd, e) not in st.cases:
                continue
            ratios, peaks = st.ratios(rd, e, "mean"), st.ratios(rd, e, "peak")
            p10, p50, p90 = (st.metric(rd, e, k) for k in ("rel_p10", "rel_p50", "rel_p90"))
            lo, hi = PAPER[e]
            band = (f"{fnum(mean_std(p10)[0])}-{fnum(mean_std(p90)[0])} ({fnum(mean_std(p50)[0])})"
                    if p10 else "-")
            at_e = [a for a, _ in st.pairs(rd, e, "mean_fy")]
            L.append(f"| {label(rd)} | {e} | {len(ratios)} | {ms(st.reference(rd, e))} | {ms(at_e)} "
                     f"| {mean_ci(ratios)} | {rom_ci(st.of_means(rd, e, 'mean'))} "
                     f"| {', '.join(f'{r:.2f}' for r in ratios)} | {in_range(ratios, e)} of {len(ratios)} | {band} "
                     f"| {mean_ci(peaks)} | {rom_ci(st.of_means(rd, e, 'peak'))} "
                     f"| {', '.join(f'{r:.2f}' for r in peaks)} | {in_range(peaks, e)} of {len(peaks)} "
                     f"| {lo}-{hi} | {st.verdict(rd, e, 'mean')[0]} / {st.verdict(rd, e, 'peak')[0]} |")
    return L


def peak_sensitivity(st, study, best_peak, taus=(0.005, 0.01, 0.02, 0.05)):
    """The peak ratio against the grain count (from the CSV) and the filter width (from the runs
    on disk: the CSV holds the peaks at tau = 0.01 s only)."""
    L = ["### The peak ratio: grain count and filter width", ""]
    grains = [x for x in effects(st, metric="peak") if x[0] == "grains"]
    other = tuple("diameters" if i == 2 else v for i, v in enumerate(BASELINE))
    if grains and (other, "1e8") in st.cases:
        _, _, d, se, t, n = grains[0]
        m0, m1 = mean_std(st.ratios(BASELINE, "1e8"))[0], mean_std(st.ratios(other, "1e8"))[0]
        L.append(f"- **Grain count.** The 2000-grain reading (*diameters*: 3-5 mm diameters, a slab 5 mm thick) "
                 f"was run with the baseline's other choices only (paper's rule, G = 0.3 E, stiffened bed). There, "
                 f"at E = 1e8, the peak ratio goes from {short(st, BASELINE, '1e8', 'peak')}, with 600 grains, to "
                 f"{short(st, other, '1e8', 'peak')}, with 2000: {d:+.2f} ± {se:.2f} (Welch's standard error, "
                 f"t = {t:.1f}). The mean-force ratio goes from {m0:.2f} to {m1:.2f}"
                 f"{', the other way' if (m1 - m0) * d < 0 else ''}. The peak-closest reading "
                 f"({label(best_peak)}) was run with 600 grains only.")
    reading = dict(zip(("rule", "G", "grains", "bed"), best_peak)) if best_peak else None
    on_disk = {}
    if reading and hasattr(study, "peaks_on_disk"):
        for e in PAPER:
            if (best_peak, e) in st.cases:
                by_tau = study.peaks_on_disk(reading, float(e), taus)
                if by_tau:
                    on_disk[e] = by_tau
    if on_disk:
        L += [f"- **Filter width.** The peak ratio of {label(best_peak)} recomputed from its runs on disk with other "
              "widths of eq 47's filter (tau = 0.01 s is the paper's and the tables'):", "",
              "| E (Pa) | tau (s) | seeds | peak ratio: mean of per-seed ratios ± sd (95 % CI) "
              "| ratio of mean peaks (95 % CI) | seeds in the paper's range |", "|---|---|---|---|---|---|"]
        for e, by_tau in on_disk.items():
            for tau, pairs in by_tau.items():
                r = [a / b for a, b in pairs]
                rom = ratio_of_means([a for a, _ in pairs], [b for _, b in pairs])
                L.append(f"| {e} | {tau:g} | {len(r)} | {mean_ci(r)} | {rom_ci(rom)} | {in_range(r, e)} of {len(r)} |")
    else:
        L.append("- **Filter width.** docs/keel_study.csv holds each run's peak at tau = 0.01 s only (the paper's "
                 "width), so its dependence on the filter width cannot be read from it. With the runs in out/study/, "
                 "`/usr/bin/python3 scripts/keel_study.py peaks --tau 0.005 0.01 0.02 0.05` (and the reading's "
                 "options, as for `run`) prints it, and `report` adds it here.")
    L.append("")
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


def lammps_section(root, st=None):
    path = os.path.join(root, "docs", "keel_lammps_force.csv")
    if not os.path.exists(path):
        return []
    by = {}
    for r in csv.DictReader(open(path)):
        by.setdefault((r["E"], r["code"], r["rule"]), {})[int(r["seed"])] = float(r["mean_keel_fy_N"])
    L = ["## The LAMMPS cross-check", "",
         "docs/keel_lammps.md (bench/keel_force.sh): LAMMPS 20220106 against demmat on the same 10 beds. It checks "
         "the two codes against each other on a set-up of its own, not the study's, so its numbers are not like for "
         "like with the tables above:", "",
         "- G = E / 2.4 (about 0.42 E, as LAMMPS's `hertz/material` derives it), where the study takes 0.3 E;",
         "- beds settled by demmat and relaxed under a light drag (the study's *relaxed* bed, not the *stiffened* "
         "bed of its closest reading), handed to both codes;",
         "- walls 1.2 times stiffer than a wall of the grain's material: LAMMPS 20220106's `fix wall/gran` takes "
         "E* = E / (2 (1 - nu)) for a wall where its pair style takes E / (2 (1 - nu^2)), and demmat's walls were "
         "given a material that mixes to it. That is the 2022 LAMMPS's convention: current LAMMPS "
         "(src/GRANULAR/gran_sub_mod.cpp, `mix_stiffnessE_wall`) takes E / (2 (1 - nu^2)) for a wall, the mixing "
         "of a pair of grains, as the paper's walls of \"particles of infinite radius\" and the study's walls of "
         "the grain material have it;",
         "- velocity Verlet and Mindlin's 8 G* a (the study: Gear 5th order and 16/3 G* a, eq 26);",
         "- the mean of the unfiltered keel F_y sampled every 1 ms over 0.1-0.4 s of a 0.4 s penetration (the "
         "study: the filtered F_ky over 0.011-0.5 s).", "",
         "Its CSV, docs/keel_lammps_force.csv, holds each run's mean force only, so the peak ratio of the table "
         "above cannot be formed for it. Ratios of means with the delta-method t interval over the beds; paired "
         "differences (demmat - LAMMPS) / LAMMPS per bed as mean ± sd, with the t interval of their mean:", "",
         "| E (Pa) | demmat, its own keel / LAMMPS: ratio of means (95 % CI) | paired difference "
         "| demmat, LAMMPS's keel / LAMMPS: ratio of means (95 % CI) | paired difference "
         "| paper's rule against LAMMPS's, demmat's keel |", "|---|---|---|---|---|---|"]

    def paired(a, b):
        seeds = sorted(set(a) & set(b))
        rel = [(a[s] - b[s]) / b[s] for s in seeds]
        m, sd = mean_std(rel)
        lo, hi = confidence_interval(rel)
        t = m / (sd / math.sqrt(len(rel))) if sd > 0 else math.inf
        sig = "significant" if abs(t) > t_critical(len(rel) - 1) else "not significant"
        rom = ratio_of_means([a[s] for s in seeds], [b[s] for s in seeds])
        return rom, (lo, hi), (f"{100 * m:+.0f} ± {100 * sd:.0f} % (95 % CI {100 * lo:+.0f} to {100 * hi:+.0f} %, "
                              f"n = {len(rel)}, t = {t:.1f}, {sig})")
    same_keel = []
    for e in ("1e6", "1e8"):
        lammps = by.get((e, "lammps", "spring_direction"), {})
        own = by.get((e, "demmat", "spring_direction"), {})
        keel = by.get((e, "demmat", "spring_direction_lammps_keel"), {})
        slip = by.get((e, "demmat", "slip_velocity"), {})
        if not (lammps and own and keel and slip):
            continue
        r1, _, d1 = paired(own, lammps)
        r2, c2, d2 = paired(keel, lammps)
        _, _, d3 = paired(slip, own)
        same_keel.append((e, r2, c2))
        L.append(f"| {e} | {rom_ci(r1)} | {d1} | {rom_ci(r2)} | {d2} | {d3} |")
    L.append("")
    if same_keel:
        ok = [e for e, r, _ in same_keel if abs(r[0] - 1) <= 0.1]
        n_beds = len(set(by[("1e6", "lammps", "spring_direction")]))
        widest = max(max(abs(c[0]), abs(c[1])) for _, _, c in same_keel)
        L += ["With the same keel (LAMMPS's two plates as demmat mesh walls), demmat's mean force over the beds is "
              + " and ".join(f"{r[0]:.3f} of LAMMPS's at E = {e}" for e, r, _ in same_keel)
              + ": as point estimates, " + " and ".join(f"{100 * (r[0] - 1):+.1f} %" for _, r, _ in same_keel)
              + ". The 95 % intervals are " + " and ".join(f"{r[1]:.2f}-{r[2]:.2f}" for _, r, _ in same_keel)
              + " for the ratio of means, and " + " and ".join(f"{100 * c[0]:+.0f} to {100 * c[1]:+.0f} %"
                                                               for _, _, c in same_keel)
              + " for the mean paired difference. Agreement within 10 % holds at most as a point estimate"
              + (f" (at E = {', '.join(ok)} only)" if len(ok) < len(same_keel) else "")
              + f": over {n_beds} beds the intervals do not exclude differences up to {100 * widest:.0f} %.", ""]
    rows = []
    for code, rule, name in (("lammps", "spring_direction", "LAMMPS"),
                             ("demmat", "spring_direction_lammps_keel", "demmat, LAMMPS's keel"),
                             ("demmat", "spring_direction", "demmat, its own keel, spring-direction rule"),
                             ("demmat", "slip_velocity", "demmat, its own keel, the paper's rule")):
        a, b = by.get(("1e8", code, rule), {}), by.get(("1e6", code, rule), {})
        seeds = sorted(set(a) & set(b))
        if len(seeds) > 1:
            fa, fb = [a[s] for s in seeds], [b[s] for s in seeds]
            rows.append((name, [x / y for x, y in zip(fa, fb)], ratio_of_means(fa, fb), correlation(fa, fb)))
    if rows:
        L += ["The ratio of E = 1e8 to E = 1e6 on those beds (G = E / 2.4, mean F_y over 0.1-0.4 s):", "",
              "| code | beds | mean of per-bed ratios ± sd (95 % CI) | ratio of means (95 % CI) "
              "| r of a bed's forces at 1e6 and 1e8 |", "|---|---|---|---|---|"]
        L += [f"| {name} | {len(ratios)} | {mean_ci(ratios)} | {rom_ci(rom)} | {r:.2f} |"
              for name, ratios, rom, r in rows]
        name, ratios, rom, r = rows[0]
        L += [""]
        if abs(r) < 0.2:
            L[-1] += (f"A bed's two forces are nearly uncorrelated ({name}: r = {r:.2f}): pairing the beds removes "
                      "none of their scatter, and ")
        else:
            L[-1] += f"With {name}'s r = {r:.2f}, "
        L[-1] += ("a mean of per-bed ratios is pulled up by the beds whose E = 1e6 force is small: "
                  f"for {name} it is {mean_std(ratios)[0]:.2f}, the ratio of means {rom[0]:.2f} (95 % CI "
                  f"{span(rom[1], rom[2], f2)}). Neither is like for like with the study's ratios: G, the bed, the "
                  "walls and the window differ (above).")
        if st is not None:
            study = [st.of_means(rd, "1e8", "mean")[0] for rd in st.readings()
                     if rd[1] == "0.3E" and len(st.ratios(rd, "1e8")) >= 2]
            if study:
                L[-1] += (f" The study's ratios of means at E = 1e8 with G = 0.3 E are {min(study):.2f}-"
                          f"{max(study):.2f} over its readings.")
        L.append("")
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
          "Two quantities of each run's filtered F_ky (eq 47, tau = 0.01 s) over the penetration after first "
          "contact (0.011-0.5 s after the keel starts): its time mean, and its peak (the maximum of the filtered "
          "curve, the highest point of the paper's Fig 12). Each is set against the E = 1e6 run of the same seed "
          "two ways: the *mean of per-seed ratios* (each seed's value at E over its value at 1e6, then averaged; "
          "± its standard deviation, and the 95 % confidence interval of the mean, Student's t over the seeds), "
          "and the *ratio of means* (the sum over the seeds at E over the sum at 1e6; its 95 % interval from the "
          "linearised ratio estimator, Student's t over the seeds). The paper's Fig 13 plots "
          "<F_ky(E)> / <F_ky(1e6)>, a ratio of two curves; its text quotes a range of factors without saying "
          "which point of the curves they come from. Fig 13 curve: the percentiles of the relative curve "
          "F_ky(E)(t) / F_ky(1e6)(t) over t >= 0.05 s, averaged over the seeds. Verdict, for the means and for "
          "the peaks: *consistent* where the interval of the mean of per-seed ratios overlaps the paper's range "
          "(with few seeds and a wide interval that is a weak statement), *below* or *above* where it lies "
          "wholly outside.", ""]
    L += readings_table(st) + [""]
    L += peak_sensitivity(st, study, best_peak=st.closest("peak"))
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
    L += lammps_section(root, st)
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


def effects(st, e="1e8", metric="mean"):
    """Each single change from the baseline reading at E: the difference of the means of the
    per-seed ratios of the metric, its standard error (Welch) and t."""
    base = st.ratios(BASELINE, e, metric)
    out = []
    for axis, k in (("rule", 0), ("G", 1), ("grains", 2), ("bed", 3)):
        for rd in st.readings():
            if sum(a != b for a, b in zip(rd, BASELINE)) != 1 or rd[k] == BASELINE[k]:
                continue
            other = st.ratios(rd, e, metric)
            if len(other) < 2 or len(base) < 2:
                continue
            (m1, s1), (m2, s2) = mean_std(base), mean_std(other)
            se = math.sqrt(s1 ** 2 / len(base) + s2 ** 2 / len(other))
            out.append((axis, rd[k], m2 - m1, se, (m2 - m1) / se if se > 0 else math.inf, len(other)))
    return out


def where(m, e):
    """Where a value lies against the paper's range at E, and how far from its nearer end."""
    lo, hi = PAPER[e]
    if m < lo:
        return f"{lo - m:.2f} below the paper's {lo}-{hi}"
    if m > hi:
        return f"{m - hi:.2f} above the paper's {lo}-{hi}"
    if m - lo <= hi - m:
        return f"inside the paper's {lo}-{hi}, {m - lo:.2f} above its lower end"
    return f"inside the paper's {lo}-{hi}, {hi - m:.2f} below its upper end"


def short(st, rd, e, metric):
    """'X (95 % CI a-b; ratio of means Y), k of n seeds in the paper's range'."""
    r = st.ratios(rd, e, metric)
    a, b = confidence_interval(r)
    return (f"{mean_std(r)[0]:.2f} (95 % CI {span(a, b, f2)}; ratio of means {st.of_means(rd, e, metric)[0]:.2f}), "
            f"{in_range(r, e)} of {len(r)} seeds in the paper's range")


def both_ratios(st, rd, e, metric):
    """'mean of per-seed ratios X (95 % CI a-b), ratio of means Y (95 % CI c-d), k of n seeds in the
    paper's range' for one reading, E and metric."""
    r = st.ratios(rd, e, metric)
    a, b = confidence_interval(r)
    rom = st.of_means(rd, e, metric)
    return (f"mean of per-seed ratios {mean_std(r)[0]:.2f} (95 % CI {span(a, b, f2)}), ratio of means "
            f"{rom[0]:.2f} (95 % CI {span(rom[1], rom[2], f2)}), {in_range(r, e)} of {len(r)} seeds in the paper's "
            f"{PAPER[e][0]}-{PAPER[e][1]}")


def FINDINGS(st, best):
    """The answer, first: every number quoted is taken from the table it summarises."""
    L = ["## The answer", ""]
    if best is None:
        return L + ["Not enough runs yet (a reading needs at least two seeds at E = 1e8 or 1e11).", ""]
    at8 = [(rd, st.verdict(rd, "1e8")[0]) for rd in st.readings() if len(st.ratios(rd, "1e8")) >= 2]
    below8 = [rd for rd, v in at8 if v == "below"]
    top8 = max((mean_std(st.ratios(rd, "1e8"))[0], rd) for rd, _ in at8)
    rom8 = st.of_means(top8[1], "1e8")
    roms_below = all(st.of_means(rd, "1e8")[2] < PAPER["1e8"][0] for rd, _ in at8)
    if len(below8) == len(at8):
        L.append(f"- **No reading reproduces the paper's increase of the mean force at E = 1e8.** Over the "
                 f"{len(at8)} readings run, every 95 % confidence interval of the mean of per-seed ratios of the "
                 f"mean filtered F_ky lies below the paper's 1.9-2.9"
                 + (", and so does every interval of the ratio of means" if roms_below else "")
                 + f"; the highest is {top8[0]:.2f} ({label(top8[1])}; its ratio of means {rom8[0]:.2f}, 95 % CI "
                 f"{rom8[1]:.2f}-{rom8[2]:.2f}).")
    else:
        ok = [label(rd) for rd, v in at8 if v != "below"]
        L.append(f"- At E = 1e8, {len(ok)} of {len(at8)} readings have a 95 % interval of the mean of per-seed "
                 f"ratios of the mean force reaching the paper's 1.9-2.9: {'; '.join(ok)}. The highest is "
                 f"{top8[0]:.2f} ({label(top8[1])}; its ratio of means {rom8[0]:.2f}).")
    for rd in st.readings():
        if len(st.ratios(rd, "1e11")) >= 2:
            L.append(f"- E = 1e11, {label(rd)}, mean force: {both_ratios(st, rd, '1e11', 'mean')}: "
                     f"{st.verdict(rd, '1e11')[0]}.")
    parts = [f"{e} / 1e6: {both_ratios(st, best, e, 'mean')}" for e in PAPER if len(st.ratios(best, e)) >= 2]
    L.append(f"- Closest reading by the mean force (mean of per-seed ratios nearest the paper's ranges, over the "
             f"moduli run): **{label(best)}**: {'; '.join(parts)}.")
    peak = st.closest("peak")
    if peak is not None:
        parts = []
        for e in PAPER:
            r = st.ratios(peak, e, "peak")
            if len(r) < 2:
                continue
            a, b = confidence_interval(r)
            rom = st.of_means(peak, e, "peak")
            part = (f"At E = {e} the mean of per-seed ratios is {mean_std(r)[0]:.2f} (95 % CI {span(a, b, f2)}), "
                    f"{where(mean_std(r)[0], e)}; the ratio of means {rom[0]:.2f} (95 % CI "
                    f"{span(rom[1], rom[2], f2)}), {where(rom[0], e)}; {in_range(r, e)} of {len(r)} seeds inside (per seed "
                    f"{', '.join(f'{x:.2f}' for x in r)})")
            rest = sorted(r)[:-1]
            if len(rest) >= 2 and max(r) > 2 * sorted(r)[len(r) // 2]:
                # one seed far above the others carries a mean over few seeds: say what is left without it
                part += (f"; without its highest seed the mean is {mean_std(rest)[0]:.2f}, "
                         f"{where(mean_std(rest)[0], e)}")
            parts.append(part)
        mean_metrics = [v for rd in st.readings() if rd[1] == "0.3E" for e in PAPER
                        if len(st.ratios(rd, e)) >= 2
                        for v in (mean_std(st.ratios(rd, e))[0], st.of_means(rd, e)[0])]
        medians = [mean_std(st.metric(rd, e, "rel_p50"))[0] for rd in st.readings() if rd[1] == "0.3E"
                   for e in PAPER if len(st.metric(rd, e, "rel_p50")) >= 2]
        # which metric comes closer: the distance of each metric's closest reading to the ranges
        closer = st.closest("peak", with_score=True)[1] < st.closest("mean", with_score=True)[1]
        L.append(("- **The peaks come closest.** Of the metrics here, the one that comes closest to the paper is "
                  "the ratio of the peaks of the filtered curves (the highest points of Fig 12), on the reading "
                  if closer else
                  "- **The peaks.** The ratio of the peaks of the filtered curves (the highest points of Fig 12) "
                  "comes no closer to the paper than the mean force's; its closest reading is ")
                 + f"**{label(peak)}**. " + ". ".join(parts) + ". "
                 f"Every mean-force metric of the readings with G = 0.3 E stays at {min(mean_metrics):.2f}-"
                 f"{max(mean_metrics):.2f} (means of per-seed ratios and ratios of means, both moduli), and the "
                 f"medians of the Fig 13 curve at {min(medians):.2f}-{max(medians):.2f}. A peak is one point of one "
                 "curve: single events in the bed move it, and it depends on the filter width (the notes after the "
                 "readings' table); it matches the paper's factors only if they were read off the peaks of "
                 "Fig 12, which the paper does not say.")
    L += ["", "What each choice does, one at a time from the baseline (paper's rule, G = 0.3 E, radii, stiffened "
          "bed) at E = 1e8 (difference of the means of per-seed ratios, Welch's standard error; of the mean force, "
          "then of the peak):", ""]
    peaks = {(axis, value): (d, se, t, n) for axis, value, d, se, t, n in effects(st, metric="peak")}
    for axis, value, d, se, t, n in effects(st):
        p = peaks.get((axis, value))
        L.append(f"- {axis} = {value}: mean force {d:+.2f} ± {se:.2f} (t = {t:.1f}, {n} seeds)"
                 + (f"; peak {p[0]:+.2f} ± {p[1]:.2f} (t = {p[2]:.1f})" if p else ""))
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
