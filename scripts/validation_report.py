#!/usr/bin/python3
"""Regenerates docs/validation.md's numbers and figures from the engine.

Runs `build/demmat validate -o out/validation`, then draws the Fig 5 trajectories and the
convergence plot into docs/img/ and rewrites the generated part of docs/validation.md (between
the GENERATED markers). Usage: /usr/bin/python3 scripts/validation_report.py
"""
import csv
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "out", "validation")
IMG = os.path.join(ROOT, "docs", "img")
DOC = os.path.join(ROOT, "docs", "validation.md")
SCHEMES = ["gear5", "verlet", "taylor"]
LABEL = {"gear5": "Gear 5th order", "verlet": "velocity Verlet", "taylor": "Taylor"}


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def fig5():
    for test in (1, 2, 3):
        fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
        for col, partner in enumerate(("wall", "particle")):
            for row, n in enumerate((10, 30)):
                rows = read(os.path.join(OUT, f"fig5_test{test}_{partner}_{n}.csv"))
                t = [float(r["t"]) for r in rows]
                ax = axes[row][col]
                ax.plot(t, [1e3 * float(r["exact"]) for r in rows], "k-", lw=2.5, label="analytical")
                for s, style in zip(SCHEMES, ("o-", "s--", "^:")):
                    ax.plot(t, [1e3 * float(r[s]) for r in rows], style, ms=3, lw=1, label=LABEL[s])
                ax.set_title(f"Test {test}, particle-{partner}, dt = T_c/{n}")
                ax.set_ylabel("z of the moving particle (mm)")
                ax.grid(alpha=0.3)
            axes[1][col].set_xlabel("t (s)")
        axes[0][0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(IMG, f"fig5_test{test}.png"), dpi=110)
        plt.close(fig)


def fitted_order(rows, test, partner, scheme):
    pts = [(math.log(float(r["dt"])), math.log(float(r["error_rms_m"]))) for r in rows
           if int(r["test"]) == test and r["partner"] == partner and r["scheme"] == scheme
           and float(r["steps_per_collision"]) in (10, 20, 40, 80, 160)]
    k = len(pts)
    sx = sum(p[0] for p in pts); sy = sum(p[1] for p in pts)
    sxx = sum(p[0] ** 2 for p in pts); sxy = sum(p[0] * p[1] for p in pts)
    return (k * sxy - sx * sy) / (k * sxx - sx * sx)


def convergence():
    rows = read(os.path.join(OUT, "convergence.csv"))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for i, test in enumerate((1, 2, 3)):
        ax = axes[i]
        for s, m in zip(SCHEMES, "os^"):
            sel = [r for r in rows if int(r["test"]) == test and r["partner"] == "wall" and r["scheme"] == s]
            ax.loglog([float(r["steps_per_collision"]) for r in sel], [float(r["error_rms_m"]) for r in sel],
                      m + "-", label=f"{LABEL[s]} (order {fitted_order(rows, test, 'wall', s):.2f})")
        ax.set_title(f"Test {test}, particle-wall")
        ax.set_xlabel("T_c / dt")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("error of eq 43 (RMS, m)")
    fig.tight_layout()
    fig.savefig(os.path.join(IMG, "convergence.png"), dpi=110)
    plt.close(fig)
    return rows


def generated_section(conv):
    rows = read(os.path.join(OUT, "table2.csv"))
    lines = ["| test | partner | scheme | demmat T_c/10 | demmat T_c/30 | paper T_c/10 | paper T_c/30 |",
             "|---|---|---|---|---|---|---|"]
    for test in (1, 2, 3):
        for partner in ("wall", "particle"):
            for s in SCHEMES:
                sel = {float(r["steps_per_collision"]): r for r in rows
                       if int(r["test"]) == test and r["partner"] == partner and r["scheme"] == s}
                lines.append(f"| {test} | particle-{partner} | {LABEL[s]} | {float(sel[10]['error_rms_m']):.6f} | "
                             f"{float(sel[30]['error_rms_m']):.6f} | {float(sel[10]['paper_error_m']):.6f} | "
                             f"{float(sel[30]['paper_error_m']):.6f} |")
    lines += ["", "Fitted orders (least squares over dt = T_c/10, /20, /40, /80, /160, start at contact):", "",
              "| test | partner | Gear 5th order | velocity Verlet | Taylor |", "|---|---|---|---|---|"]
    for test in (1, 2, 3):
        for partner in ("wall", "particle"):
            lines.append(f"| {test} | particle-{partner} | " +
                         " | ".join(f"{fitted_order(conv, test, partner, s):.2f}" for s in SCHEMES) + " |")
    return "\n".join(lines)


def main():
    exe = os.path.join(ROOT, "build", "demmat")
    if not os.path.exists(exe):
        sys.exit("build/demmat not found: build first (scripts/setup.sh)")
    os.makedirs(OUT, exist_ok=True)
    os.makedirs(IMG, exist_ok=True)
    subprocess.run([exe, "validate", "-o", OUT], check=True, stdout=subprocess.DEVNULL)
    fig5()
    conv = convergence()
    text = open(DOC).read()
    begin, end = "<!-- GENERATED: scripts/validation_report.py -->", "<!-- END GENERATED -->"
    head, rest = text.split(begin)
    _, tail = rest.split(end)
    with open(DOC, "w") as f:
        f.write(head + begin + "\n" + generated_section(conv) + "\n" + end + tail)
    print(f"updated {DOC} and {IMG}")


if __name__ == "__main__":
    main()
