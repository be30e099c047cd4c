#!/usr/bin/python3
"""Granular bed shaded by the per-particle force f_i (eq 44), as in the paper's Figs 9-11.

Reads the frame of OUTDIR/particles.pvd whose time is nearest --time (the pvd XML gives each
frame's time), and draws every particle as a disc of its own radius, in data units, projected
on a coordinate plane (default x-y), filled in grey by f_i = sum_j |F_ij| (the ``force_sum``
point array, N): white = 0, black = FMAX, where FMAX is the frame's largest f_i or --fmax
(give the same --fmax to several figures so that they share one scale; larger forces are
drawn black).  A colorbar shows the scale.  The walls of the walls_*.vtp frame nearest the
same time are drawn as lines: each wall polygon projected on the plane; polygons facing the
viewer (the front and back walls of the quasi-2D slab, whose projection would cover the bed)
are left out; infinite plane walls (run.json type "plane") are clipped to the view,
which the particles and the finite walls set.  Equal aspect.

Usage
  plot_bed.py OUTDIR --time T -o fig.png [--stage NAME] [--plane xy] [--fmax F]
              [--no-walls] [--title TEXT]

--time is the simulation time, or with --stage the time since that stage's start (run.json),
so that the paper's "t = 0 and t = 0.4 s" of the keel penetration are
  plot_bed.py OUTDIR --stage penetrate --time 0   -o bed_t0.png --fmax 1
  plot_bed.py OUTDIR --stage penetrate --time 0.4 -o bed_t04.png --fmax 1
The script prints the frame used, its time and the largest f_i in it.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from postio import (PostError, nearest_frame, read_particles_frame, read_pvd,  # noqa: E402
                    read_run_json, read_walls_frame, run_cli, stage_at, stage_intervals)

AXES = "xyz"


def parse_plane(plane):
    """'xy' -> (0, 1, 2): the two drawn axes and the viewing axis."""
    p = plane.lower()
    if len(p) != 2 or p[0] not in AXES or p[1] not in AXES or p[0] == p[1]:
        raise PostError(f"--plane '{plane}': expected two different letters of x, y, z (e.g. xy)")
    a, b = AXES.index(p[0]), AXES.index(p[1])
    return a, b, 3 - a - b


def polygon_normal(poly):
    """Unit normal of a polygon (Newell's method); zeros for a degenerate one."""
    n = np.zeros(3)
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        n += np.array([(p[1] - q[1]) * (p[2] + q[2]), (p[2] - q[2]) * (p[0] + q[0]),
                       (p[0] - q[0]) * (p[1] + q[1])])
    norm = np.linalg.norm(n)
    return n / norm if norm > 0 else n


def wall_lines(walls, a, b, view, kinds=None):
    """Projected outlines (k+1, 2) of the wall polygons not facing the viewing axis, and for
    each whether it is an infinite plane (drawn clipped; it does not widen the view).
    kinds: wall type per wall_index from run.json ('plane', 'rectangle', ...), or None."""
    lines, infinite = [], []
    index = walls.get("wall_index")
    for k, poly in enumerate(walls["polygons"]):
        if len(poly) < 2:
            continue
        if len(poly) >= 3 and abs(polygon_normal(poly)[view]) > 0.5:
            continue
        ring = np.vstack([poly, poly[:1]])
        lines.append(ring[:, [a, b]])
        kind = None
        if kinds is not None and index is not None and 0 <= index[k] < len(kinds):
            kind = kinds[index[k]]
        infinite.append(kind == "plane")
    return lines, infinite


def wall_kinds(outdir):
    """Wall types in wall_index order from run.json's scenario, or None."""
    run = read_run_json(outdir)
    walls = ((run or {}).get("scenario") or {}).get("walls")
    return [w.get("type") for w in walls] if walls else None


def resolve_time(outdir, t, stage):
    """Simulation time for --time t [--stage]."""
    if stage is None:
        return t
    for name, start, _ in stage_intervals(outdir):
        if name == stage:
            return start + t
    names = [s[0] for s in stage_intervals(outdir)]
    raise PostError(f"{os.path.join(outdir, 'run.json')}: no stage '{stage}' with a start time "
                    f"(stages listed: {', '.join(names) or 'none, or no run.json'})")


def plot_bed(outdir, time, output, plane="xy", fmax=None, walls=True, stage=None, title=None):
    """Draw the frame nearest ``time`` (simulation time, or since ``stage``'s start) to
    ``output``.  Returns a dict: frame file, frame time, fmax used, f_i maximum, particles."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.colors import Normalize

    if not os.path.isdir(outdir):
        raise PostError(f"{outdir}: no such directory (expected a run's output directory with "
                        "particles.pvd)")
    a, b, view = parse_plane(plane)
    t_sim = resolve_time(outdir, time, stage)
    frames = read_pvd(os.path.join(outdir, "particles.pvd"))
    k, t_frame, path = nearest_frame(frames, t_sim)
    data = read_particles_frame(path)
    for name in ("radius", "force_sum"):
        if name not in data:
            raise PostError(f"{path}: no point array '{name}' (expected id, radius, force_sum, ...)")
    pts, rad, f = data["points"], np.asarray(data["radius"], float), np.asarray(data["force_sum"], float)
    f_max = float(np.max(f)) if len(f) else 0.0
    scale = fmax if fmax is not None else (f_max if f_max > 0 else 1.0)

    lines, infinite = [], []
    wall_file = None
    if walls:
        wframes = read_pvd(os.path.join(outdir, "walls.pvd"))
        _, _, wall_file = nearest_frame(wframes, t_frame)
        lines, infinite = wall_lines(read_walls_frame(wall_file), a, b, view, wall_kinds(outdir))

    xy = pts[:, [a, b]]
    if len(xy):
        lo = np.min(xy - rad[:, None], axis=0)
        hi = np.max(xy + rad[:, None], axis=0)
    else:
        lo, hi = np.zeros(2), np.ones(2)
    for ln, inf in zip(lines, infinite):
        if not inf:   # planes are drawn as large quads: let the particles and finite walls decide
            lo, hi = np.minimum(lo, ln.min(axis=0)), np.maximum(hi, ln.max(axis=0))
    span = np.maximum(hi - lo, 1e-9)
    lo, hi = lo - 0.04 * span, hi + 0.04 * span
    span = hi - lo

    width = 7.5
    fig, ax = plt.subplots(figsize=(width, max(2.5, min(12.0, width * 0.85 * span[1] / span[0]))))
    kw = dict(widths=2 * rad, heights=2 * rad, angles=np.zeros_like(rad), units="xy", offsets=xy,
              cmap="Greys", norm=Normalize(0.0, scale), edgecolors="0.45", linewidths=0.3)
    try:
        discs = EllipseCollection(offset_transform=ax.transData, **kw)
    except TypeError:   # matplotlib < 3.6
        discs = EllipseCollection(transOffset=ax.transData, **kw)
    discs.set_array(f)
    ax.add_collection(discs)
    if lines:
        ax.add_collection(LineCollection(lines, colors="tab:blue", linewidths=1.2, zorder=3))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel(f"{AXES[a]} (m)")
    ax.set_ylabel(f"{AXES[b]} (m)")
    st = stage_at(outdir, t_frame)
    if title is None:
        title = f"{os.path.basename(os.path.normpath(outdir))}: t = {t_frame:.4g} s"
        if stage is not None:
            title += f" ({t_frame - (t_sim - time):.4g} s into {stage})"
        elif st:
            title += f" (stage {st})"
    ax.set_title(title, fontsize=10)
    cb = fig.colorbar(discs, ax=ax, extend="max" if f_max > scale else "neither",
                      fraction=0.046, pad=0.03)
    cb.set_label(r"$f_i = \sum_j |F_{ij}|$ (N)")
    fig.tight_layout()
    out_dir = os.path.dirname(os.path.abspath(output))
    if not os.path.isdir(out_dir):
        raise PostError(f"{out_dir}: no such directory for the output '{output}'")
    fig.savefig(output, dpi=150)
    plt.close(fig)
    return {"frame": path, "walls_frame": wall_file, "frame_time": t_frame, "requested_time": t_sim,
            "fmax": scale, "f_max": f_max, "particles": int(len(xy))}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("outdir", help="run output directory (particles.pvd, walls.pvd)")
    p.add_argument("--time", type=float, required=True,
                   help="time of the frame, s (nearest frame is drawn)")
    p.add_argument("--stage", help="--time counts from this stage's start (run.json)")
    p.add_argument("--plane", default="xy", help="projection plane (default xy)")
    p.add_argument("--fmax", type=float, help="f_i drawn black (default: the frame's maximum)")
    p.add_argument("--no-walls", action="store_true", help="do not draw the walls")
    p.add_argument("--title", help="figure title")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    a = p.parse_args(argv)
    if a.fmax is not None and not a.fmax > 0:
        p.error("--fmax must be > 0")
    r = plot_bed(a.outdir, a.time, a.output, a.plane, a.fmax, not a.no_walls, a.stage, a.title)
    note = "" if abs(r["frame_time"] - r["requested_time"]) < 1e-9 else \
        f" (nearest to the requested {r['requested_time']:.6g} s)"
    print(f"{a.output}: frame {os.path.basename(r['frame'])} at t = {r['frame_time']:.6g} s{note}, "
          f"{r['particles']} particles, max f_i = {r['f_max']:.4g} N, black = {r['fmax']:.4g} N")
    return 0


if __name__ == "__main__":
    run_cli(main)
