#!/usr/bin/python3
"""Tracked-particle trajectories of one or several runs overlaid: the paper's Figs 5-7.

A scenario's ``output.track = [ID, ...]`` makes series.csv carry ``pID_x, pID_y, pID_z`` (and
velocities).  This script plots, for particle ID of every run given, each chosen position
component against time (one panel per component) and the second component against the first
(the path, e.g. y against x: the bounces of Fig 6), all runs overlaid in one figure with a
legend (labels: the directory names, or --labels).  Fig 5 (integration schemes) and Fig 7
(E = 1e6, 1e8, 1e11 Pa: smaller, faster rebound oscillation when stiffer) are such overlays.

Usage
  plot_trajectories.py OUTDIR [OUTDIR ...] --particle ID [--axes x,y] [--labels A B ...]
                       [--stage NAME] [--tmin S] [--tmax S] [--mm] -o fig.png

--axes: comma-separated components, one to three of x, y, z (default x,y); the path panel
plots the second against the first (none with one component).  --stage keeps one stage's rows and counts time from its
start; --tmin/--tmax cut the time axis (in the same time); --mm draws positions in mm.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from postio import PostError, read_series, run_cli, stage_start  # noqa: E402


def parse_axes(text):
    comps = [c.strip().lower() for c in text.split(",") if c.strip()]
    if not (1 <= len(comps) <= 3) or any(c not in ("x", "y", "z") for c in comps) \
            or len(set(comps)) != len(comps):
        raise PostError(f"--axes '{text}': expected one to three different components of x, y, z, "
                        "comma-separated (e.g. x,y)")
    return comps


def trajectory(outdir, particle, stage=None, tmin=None, tmax=None):
    """dict with ``t`` (s; since the stage start when stage is given) and ``x``, ``y``, ``z``
    (m) of tracked particle ``particle`` in run ``outdir``."""
    if not os.path.isdir(outdir):
        raise PostError(f"{outdir}: no such directory (expected a run's output directory with "
                        "series.csv)")
    s = read_series(outdir)
    if f"p{particle}_x" not in s:
        ids = s.tracked_ids()
        raise PostError(f"{s.path}: no columns p{particle}_x, p{particle}_y, p{particle}_z "
                        f"(tracked particles in this run: {', '.join(map(str, ids)) or 'none'}; "
                        "add the id to output.track in the scenario)")
    mask = s.stage_mask(stage)
    t = s["time"][mask] - stage_start(outdir, s, stage)
    keep = np.ones(len(t), dtype=bool)
    if tmin is not None:
        keep &= t >= tmin
    if tmax is not None:
        keep &= t <= tmax
    if not keep.any():
        raise PostError(f"{s.path}: no samples of particle {particle} between "
                        f"{tmin if tmin is not None else '-inf'} and "
                        f"{tmax if tmax is not None else 'inf'} s")
    out = {"t": t[keep], "outdir": outdir}
    for c in ("x", "y", "z"):
        out[c] = s[f"p{particle}_{c}"][mask][keep]
    return out


def plot_trajectories(outdirs, particle, output, axes=("x", "y"), labels=None, stage=None,
                      tmin=None, tmax=None, mm=False):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = labels or [os.path.basename(os.path.normpath(d)) for d in outdirs]
    trajs = [trajectory(d, particle, stage, tmin, tmax) for d in outdirs]
    scale, unit = (1e3, "mm") if mm else (1.0, "m")
    n_time = len(axes)
    has_path = len(axes) >= 2
    ncols = n_time + (1 if has_path else 0)
    fig, axs = plt.subplots(1, ncols, figsize=(4.2 * ncols, 3.8), squeeze=False)
    axs = axs[0]
    tlabel = f"time since the start of stage '{stage}' (s)" if stage else "time (s)"
    for tr, lab in zip(trajs, labels):
        for k, c in enumerate(axes):
            axs[k].plot(tr["t"], scale * tr[c], lw=1.2, label=lab)
        if has_path:
            axs[-1].plot(scale * tr[axes[0]], scale * tr[axes[1]], lw=1.2, label=lab)
            axs[-1].plot(scale * tr[axes[0]][:1], scale * tr[axes[1]][:1], "o", ms=3,
                         color=axs[-1].lines[-1].get_color())
    for k, c in enumerate(axes):
        axs[k].set_xlabel(tlabel)
        axs[k].set_ylabel(f"{c} ({unit})")
        axs[k].set_title(f"particle {particle}: {c}(t)", fontsize=10)
        axs[k].grid(alpha=0.3)
    if has_path:
        axs[-1].set_xlabel(f"{axes[0]} ({unit})")
        axs[-1].set_ylabel(f"{axes[1]} ({unit})")
        axs[-1].set_title(f"particle {particle}: path ({axes[1]} against {axes[0]}; dot = start)",
                          fontsize=10)
        axs[-1].grid(alpha=0.3)
    axs[0].legend(loc="best", fontsize=8)
    fig.tight_layout()
    out_dir = os.path.dirname(os.path.abspath(output))
    if not os.path.isdir(out_dir):
        raise PostError(f"{out_dir}: no such directory for the output '{output}'")
    fig.savefig(output, dpi=150)
    plt.close(fig)
    return trajs


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("outdirs", nargs="+", help="run output directories")
    p.add_argument("--particle", type=int, required=True, help="tracked particle id")
    p.add_argument("--axes", default="x,y", help="components to plot (default x,y)")
    p.add_argument("--labels", nargs="+", help="one label per run (default: directory names)")
    p.add_argument("--stage", help="only this stage, time counted from its start")
    p.add_argument("--tmin", type=float, help="first time to plot, s")
    p.add_argument("--tmax", type=float, help="last time to plot, s")
    p.add_argument("--mm", action="store_true", help="positions in mm")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    a = p.parse_args(argv)
    if a.labels and len(a.labels) != len(a.outdirs):
        p.error(f"--labels has {len(a.labels)} entries for {len(a.outdirs)} directories")
    axes = parse_axes(a.axes)
    trajs = plot_trajectories(a.outdirs, a.particle, a.output, axes, a.labels, a.stage,
                              a.tmin, a.tmax, a.mm)
    for d, tr in zip(a.outdirs, trajs):
        print(f"{d}: particle {a.particle}, {len(tr['t'])} samples, t = {tr['t'][0]:.6g} .. "
              f"{tr['t'][-1]:.6g} s")
    print(f"wrote {a.output}")
    return 0


if __name__ == "__main__":
    run_cli(main)
