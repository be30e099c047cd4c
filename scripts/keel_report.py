"""Writes docs/reproduction.md from the keel study's runs (scripts/keel_study.py report).

For every case and seed: the mean filtered vertical keel reaction F_ky (eqs 45, 47, tau =
0.01 s) over the penetration after first contact, the mean and oscillation (standard
deviation) of the filtered horizontal reaction F_kx (eq 46), and the run's wall time. Ratios
of F_ky to E = 1e6 are formed per seed (the same seed settles the same bed at E = 1e6
stiffness) and given as mean and spread over the seeds, for both readings of Table 3's G.
"""
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "post"))
from plot_keel import keel_summary  # noqa: E402

FIRST_CONTACT = 0.011  # s after the stage start: the keel starts 1 mm above the bed at 0.1 m/s
PAPER = {"E1e8": (1.9, 2.9), "E1e11": (2.2, 4.3)}


def mean_std(values):
    if not values:
        return float("nan"), float("nan")
    m = sum(values) / len(values)
    s = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else float("nan")
    return m, s


def fmt_ms(values, digits=3):
    m, s = mean_std(values)
    if not values:
        return "-"
    return f"{m:.{digits}g} ± {s:.{digits}g} (n = {len(values)})" if len(values) > 1 else f"{m:.{digits}g} (n = 1)"


def collect(study, cases):
    runs = {}
    for case in cases:
        for name in sorted(os.listdir(study)) if os.path.isdir(study) else []:
            if not name.startswith(case + "_s"):
                continue
            d = os.path.join(study, name)
            try:
                info = json.load(open(os.path.join(d, "run.json")))
            except (OSError, ValueError):
                continue
            if info.get("status") != "completed":
                continue
            seed = int(name.rsplit("_s", 1)[1])
            s = keel_summary(d, group="keel", tau=0.01, stage="penetrate", t_from=FIRST_CONTACT)
            runs[(case, seed)] = {"dir": d, "summary": s, "wall": info["performance"]["wall_time_s"],
                                  "steps": info["performance"]["steps"], "particles": info["derived"]["particles"],
                                  "stages": info["stages"]}
    return runs


def figures(root, runs, cases):
    img = os.path.join(root, "docs", "img", "keel")
    os.makedirs(img, exist_ok=True)
    py = sys.executable
    made = {}
    for case in cases:
        if (case, 1) not in runs:
            continue
        d = runs[(case, 1)]["dir"]
        for t in (0.0, 0.4):
            out = os.path.join(img, f"bed_{case}_t{t:.1f}.png")
            subprocess.run([py, os.path.join(HERE, "post", "plot_bed.py"), d, "--stage", "penetrate", "--time", str(t),
                            "--title", f"{cases[case][3]}, t = {t:.1f} s after the keel starts", "-o", out],
                           check=True, capture_output=True)
            made[(case, t)] = os.path.relpath(out, os.path.join(root, "docs"))
    for reading in ("Gfixed", "G03E"):
        group = ["E1e6", f"E1e8_{reading}", f"E1e11_{reading}"]
        have = [c for c in group if (c, 1) in runs]
        if len(have) < 2:
            continue
        absolute = os.path.join(img, f"keel_force_{reading}_absolute.png")
        relative = os.path.join(img, f"keel_force_{reading}_relative.png")
        subprocess.run([py, os.path.join(HERE, "post", "plot_keel.py"), *[runs[(c, 1)]["dir"] for c in have],
                        "--labels", *[cases[c][3] for c in have], "--tau", "0.01", "--stage", "penetrate",
                        "-o", absolute, "--relative", relative], check=True, capture_output=True)
        made[reading] = (os.path.relpath(absolute, os.path.join(root, "docs")),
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


def write_report(root, study, cases):
    runs = collect(study, cases)
    if not runs:
        sys.exit(f"no completed runs in {study}: run 'scripts/keel_study.py run' first")
    made = figures(root, runs, cases)
    L = []
    L += ["# Keel penetration: the paper's section 5 reproduced", "",
          "Generated by `/usr/bin/python3 scripts/keel_study.py report` from the runs of "
          "`scripts/keel_study.py run` (examples/keel.toml with `--set` overrides for E, dt, G and the seed). "
          "Do not edit by hand.", ""]
    L += ["## Set-up", "",
          "- Slab: width 0.25 m (x), gravity along -y, thickness a = 2 R_max = 10 mm (z) between front and back "
          "walls; floor and side walls are planes; every wall of the grain material.",
          "- Grains (Table 3): radius uniform in 3-5 mm, density 2000 kg/m^3, nu = 0.2, gamma_n = gamma_t = 10 1/s, "
          "mu = 0.3, Hertz normal force, Kohring-Mindlin tangential force, Gear 5th-order integrator.",
          "- Particle count: 2000 spheres of radius 3-5 mm do not fit one sphere thick in 0.25 m x 0.15 m "
          "(they would need a bed about 0.5 m deep). We keep the radii and the box and pour 600 spheres, "
          "which settle to a bed about 0.14 m deep. (If Table 3's 3-5 mm were diameters, about 2000 would fill "
          "the box; the paper does not say.)",
          "- Keel: one rigid wall of two rectangles 80 mm long meeting at a tip, 60 degrees between them, "
          "spanning the slab's thickness (a sphere at the tip has one contact with it, not one per flank); "
          "lowered until its first contact is 1 mm away, then driven down at 0.1 m/s for 0.5 s.",
          "- Bed: poured from a lattice with random velocities (seed = the run's seed); settled with contacts "
          "capped at the E = 1e6 Pa material (E* scaled to E = 1e6 Pa, G* to G = 0.3e6 Pa), dt = 1e-5 s and a "
          "background drag of 5 1/s until the kinetic energy is below 1e-6 J (at least 0.3 s), so that one seed "
          "gives the same settled bed for every E and both G readings; then the stiffness ramped log-linearly to "
          "the full E and G over 0.05 s at the run's dt under a drag of 1000 1/s, and relaxed at full stiffness "
          "until the kinetic energy is below 1e-6 J; the penetration runs without any aid. (Without the strong "
          "drag the E = 1e11 bed bursts while its overlaps relax: contacts fall from about 1800 to a handful and "
          "the keel then meets a bed in flight.)",
          "- Time steps (Table 3): 1e-5, 1e-6, 2e-7 s for E = 1e6, 1e8, 1e11 Pa.",
          "- G: Table 3 prints G = 0.3e6 Pa for all E ('G fixed'); the reading G = 0.3 E is run too. At E = 1e6 "
          "both are the same run.",
          f"- Means are time-weighted over the penetration from first contact ({FIRST_CONTACT} s after the "
          "stage start) to its end; the horizontal force's oscillation is the standard deviation of the filtered "
          "F_kx over the same window.", ""]
    L += ["## Keel reaction per case", "",
          "| case | runs | mean filtered F_ky (N) | mean filtered F_kx (N) | std of filtered F_kx (N) | max raw F_ky (N) |",
          "|---|---|---|---|---|---|"]
    for case in cases:
        sel = [runs[k]["summary"] for k in sorted(runs) if k[0] == case]
        if not sel:
            continue
        L.append(f"| {cases[case][3]} | {len(sel)} | {fmt_ms([s['mean_fy'] for s in sel])} | "
                 f"{fmt_ms([s['mean_fx'] for s in sel])} | {fmt_ms([s['std_fx'] for s in sel])} | "
                 f"{fmt_ms([s['max_fy'] for s in sel])} |")
    L += ["", "## Ratios to E = 1e6 Pa (mean filtered F_ky, paired by seed)", "",
          "| ratio | G reading | demmat: mean ± std over seeds | per seed | paper |", "|---|---|---|---|---|"]
    for e in ("E1e8", "E1e11"):
        for reading, rname in (("Gfixed", "G = 0.3e6 Pa"), ("G03E", "G = 0.3 E")):
            case = f"{e}_{reading}"
            ratios = [runs[(case, s)]["summary"]["mean_fy"] / runs[("E1e6", s)]["summary"]["mean_fy"]
                      for (c, s) in sorted(runs) if c == case and ("E1e6", s) in runs]
            lo, hi = PAPER[e]
            L.append(f"| {e[1:].replace('e', 'e')} / 1e6 | {rname} | {fmt_ms(ratios)} | "
                     f"{', '.join(f'{r:.2f}' for r in ratios) or '-'} | {lo}-{hi} |")
    def inside(case, lo, hi):
        vals = [runs[(case, sd)]["summary"]["mean_fy"] / runs[("E1e6", sd)]["summary"]["mean_fy"]
                for (c, sd) in sorted(runs) if c == case and ("E1e6", sd) in runs]
        return f"{sum(lo <= v <= hi for v in vals)} of {len(vals)} seeds inside it"

    def ratio_of(case):
        vals = [runs[(case, sd)]["summary"]["mean_fy"] / runs[("E1e6", sd)]["summary"]["mean_fy"]
                for (c, sd) in sorted(runs) if c == case and ("E1e6", sd) in runs]
        return mean_std(vals)[0]
    L += ["", "### What agrees with the paper and what does not", "",
          f"- With G = 0.3 E, stiffening the grains raises the vertical keel reaction: E = 1e8 gives "
          f"{ratio_of('E1e8_G03E'):.2f} times the E = 1e6 force, against the paper's 1.9-2.9 "
          f"({inside('E1e8_G03E', 1.9, 2.9)}); E = 1e11 gives {ratio_of('E1e11_G03E'):.2f} times, below the paper's 2.2-4.3. The "
          "paper's ranking of 1e8 and 1e11 does not reproduce: our E = 1e11 force is below the E = 1e8 one.",
          f"- With G fixed at 0.3e6 Pa as printed, the ratios are {ratio_of('E1e8_Gfixed'):.2f} (E = 1e8) and "
          f"{ratio_of('E1e11_Gfixed'):.2f} (E = 1e11): at E = 1e11 the tangential spring is about 1e-5 of the "
          "normal one (k_t / k_n = 8 G* / 3 E*), friction is hardly mobilised during the short stiff contacts, "
          "and the keel meets an almost frictionless bed. That reading cannot give the paper's increase; G = 0.3 E "
          "comes much closer, which suggests the paper's G scaled with E.",
          "- As in the paper, the mean horizontal reaction is close to zero (within its spread over seeds), and "
          "the vertical reaction curves are irregular, more so at high E (Figs 12-13). The oscillation of the "
          "horizontal reaction grows from E = 1e6 to E = 1e8; at E = 1e11 it grows with G = 0.3 E and falls "
          "with G fixed.",
          "- Force chains: at E = 1e6 f_i is spread over many grains; at high E it concentrates in a few chains "
          "(Figs 9-11 below), as the paper describes.",
          "- The spread over seeds is large (the keel force is dominated by a few chains under its tip), so a "
          "single bed, as in the paper, can land anywhere within about +-30 % of these means.", ""]
    L += ["", "## Figures", ""]
    for case in cases:
        if (case, 0.0) in made:
            L.append(f"**{cases[case][3]}** (seed 1), f_i = sum_j |F_ij| (eq 44) in grey, at the keel's start and "
                     "0.4 s later (the paper's Figs 9-11):")
            L.append("")
            L.append(f"![{case} t=0]({made[(case, 0.0)]}) ![{case} t=0.4]({made[(case, 0.4)]})")
            L.append("")
    for reading, rname in (("Gfixed", "G = 0.3e6 Pa"), ("G03E", "G = 0.3 E")):
        if reading in made:
            L.append(f"Filtered vertical keel reaction, seed 1, {rname}: absolute (Fig 12) and relative to "
                     "E = 1e6 (Fig 13):")
            L.append("")
            L.append(f"![absolute]({made[reading][0]}) ![relative]({made[reading][1]})")
            L.append("")
    L += ["## Figs 6-7: the box and the elasticity test", "",
          "examples/box_fig6{b,c,d}.toml (Table 1's sphere, density 1000 kg/m^3, mu = 0.5, in a 0.5 m x 0.5 m box, "
          "dropped from 0.3 m with v0x = 0.5 m/s, and v0y = 0.5 m/s in d) and examples/elasticity_fig7.toml "
          "(a grain of R = 4 mm hitting the floor at 0.5 m/s, E = 1e6, 1e8, 1e11 Pa): trajectory of the sphere's "
          "centre. Stiffer grains rebound with a smaller overlap and a shorter contact, as in the paper's Fig 7.", ""]
    for title, path in small_figures(root):
        L += [f"{title}:", "", f"![{title}]({path})", ""]
    L += ["## Run times", "",
          "On this 2-core machine, two runs at a time (each on one core, sharing the machine):", "",
          "| case | runs | steps per run | wall time per run (s) | us per particle-step |", "|---|---|---|---|---|"]
    for case in cases:
        sel = [runs[k] for k in sorted(runs) if k[0] == case]
        if not sel:
            continue
        us = [1e6 * r["wall"] / (r["steps"] * r["particles"]) for r in sel]
        L.append(f"| {cases[case][3]} | {len(sel)} | {fmt_ms([r['steps'] for r in sel], 7)} | "
                 f"{fmt_ms([r['wall'] for r in sel])} | {fmt_ms(us)} |")
    L.append("")
    path = os.path.join(root, "docs", "reproduction.md")
    with open(path, "w") as f:
        f.write("\n".join(L) + "\n")
    print(f"wrote {path}")
