#!/usr/bin/python3
"""Angle of repose of a conical pile from a demmat run (examples/rolling_pile.toml,
examples/cohesive_pile.toml; docs/pile_study.md).

    bench/repose.py OUTDIR [--sectors 8] [--bin 1.0] [--window 0.2 0.8] [--toe 1.5]
                           [--axis X Y] [--floor Z] [--material NAME] [--profile]
                           [--csv FILE] [--label NAME]

Reads the last OUTDIR/particles_NNNNNN.vtu (sphere centres and the "radius" array; python3's
vtk module) and OUTDIR/run.json (for the CSV row), and prints the angle in degrees with a
spread.

Method
------
1. Floor and axis. The floor level z0 is the lowest sphere bottom, min(z - R) (or --floor).
   The surface of a sphere is its top, z + R - z0. The pile height H is the highest top. The
   pile's axis (x_a, y_a) is the centroid of the spheres whose top is above H / 2: for a cone
   those lie about the axis, while beads that bounced off and lie loose on the floor, far from
   the pile, do not count (or --axis).
2. Surface profile h(r). About the axis the plane is cut into `--sectors` equal azimuthal
   sectors (8), and each sector into radial bins of `--bin` mean diameters (1.0). In each bin
   the surface height h is the highest sphere top: the free surface as seen from above. Bins
   with no sphere are empty and skipped.
3. Flank. The top cap (flattened by the pour stream's impacts) and the toe (the foot of the
   pile, where it meets the floor, and the carpet of beads that bounced off and rolled out,
   one bead high) are not the slope. The flank is taken as the bins whose height lies within
   `--window` (0.2 .. 0.8) of H and at least `--toe` mean diameters (1.5) above the floor: the
   toe is the first bin beyond the highest one that lies below that bottom (so the carpet, a
   single layer topping out at one diameter, and loose beads never count), and the flank is
   the contiguous run of bins inward from the toe up to the first one above the window's top
   (so a dip in the cap is not taken for flank). A straight line h = a + b r is fitted to the
   flank's bins by least squares, and the sector's angle is atan(-b). A sector with fewer than
   three flank bins is left out.
4. Result. The angle is the mean of the sectors' angles, the spread their standard deviation
   (the pile's own asymmetry and the roughness of a surface a few beads high: it is what a
   second pour of the same pile would scatter by, roughly, not an error of the mean); the
   standard error, sd / sqrt(sectors), is printed too, and so is the median of the sectors'
   angles (it shrugs off one odd sector). The sectors are fitted one by one, not pooled into
   one fit: each sector's flank starts at its own radius (the pile is not quite round), and a
   single line through all of them can come out flatter than any of them (it did, by half, on
   a 1000-bead pile).

With --profile the azimuthally pooled h(r) (the mean over sectors of each bin's height) is
printed as well, to check by eye where the cap and the toe are.

With --csv FILE a row is appended to FILE (its header written if FILE is new or empty):
    scenario, model, mu_r, surface_energy, particles, angle_deg, spread_deg, wall_s, seed, dt_s
scenario is the scenario file's name without .toml (or --label), model the contact law's
rolling and cohesion choices ("epsd", "epsd+jkr", "none"), mu_r and surface_energy those of the
particles' material (--material, default: the only material with a density), particles the
count in the last frame, wall_s the run's wall time from run.json, seed the run's
simulation.seed (the pour's random numbers), dt_s its simulation.dt. An existing FILE must
have this header.

Needs numpy and vtk only (Debian: python3-numpy, python3-vtk9); run with /usr/bin/python3.
"""

import argparse
import glob
import json
import math
import os
import re
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

CSV_COLUMNS = ["scenario", "model", "mu_r", "surface_energy", "particles", "angle_deg", "spread_deg", "wall_s", "seed", "dt_s"]


def last_frame(outdir):
    frames = []
    for path in glob.glob(os.path.join(outdir, "particles_*.vtu")):
        m = re.fullmatch(r"particles_(\d+)\.vtu", os.path.basename(path))
        if m:
            frames.append((int(m.group(1)), path))
    if not frames:
        sys.exit(f"repose.py: no particles_NNNNNN.vtu in {outdir}")
    return max(frames)[1]


def read_spheres(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if grid.GetNumberOfPoints() == 0:
        sys.exit(f"repose.py: {path} holds no particles")
    centres = vtk_to_numpy(grid.GetPoints().GetData()).astype(float)
    radius = grid.GetPointData().GetArray("radius")
    if radius is None:
        sys.exit(f"repose.py: {path} has no 'radius' point array")
    return centres, vtk_to_numpy(radius).astype(float)


def fit_slope(r, h):
    """Least-squares slope b of h = a + b r."""
    A = np.column_stack([np.ones_like(r), r])
    coef, *_ = np.linalg.lstsq(A, h, rcond=None)
    return float(coef[1])


def profile(r, top, bin_width, n_bins):
    """Highest sphere top per radial bin (nan where a bin is empty)."""
    idx = np.floor(r / bin_width).astype(int)
    keep = idx < n_bins
    h = np.full(n_bins, np.nan)
    np.fmax.at(h, idx[keep], top[keep])  # fmax ignores the initial nan
    return h


def flank_bins(h, lo, hi):
    """Indices of the bins on the flank: the toe is the first bin beyond the highest one that is
    below lo; from there inward, the bins with lo <= h <= hi, up to the first one above hi (so a
    dip in the cap, below hi but inside a higher bin, is not taken for the flank)."""
    if np.all(np.isnan(h)):
        return np.array([], dtype=int)
    peak = int(np.nanargmax(h))
    toe = len(h)
    for k in range(peak + 1, len(h)):
        if np.isfinite(h[k]) and h[k] < lo:
            toe = k
            break
    chosen = []
    for k in range(toe - 1, peak, -1):
        if np.isnan(h[k]):
            continue
        if h[k] > hi:
            break
        chosen.append(k)
    return np.array(sorted(chosen), dtype=int)


def measure(centres, radii, sectors, bin_diameters, window, toe, axis=None, floor=None):
    z0 = np.min(centres[:, 2] - radii) if floor is None else floor
    top = centres[:, 2] + radii - z0
    H = float(top.max())
    if axis is None:
        upper = top > 0.5 * H
        axis = centres[upper, :2].mean(axis=0)
    axis = np.asarray(axis, dtype=float)
    d = centres[:, :2] - axis
    r = np.hypot(d[:, 0], d[:, 1])
    phi = np.mod(np.arctan2(d[:, 1], d[:, 0]), 2 * np.pi)
    bin_width = bin_diameters * 2.0 * float(np.mean(radii))
    n_bins = int(np.ceil(r.max() / bin_width)) + 1
    centres_r = (np.arange(n_bins) + 0.5) * bin_width
    lo, hi = max(window[0] * H, toe * 2.0 * float(np.mean(radii))), window[1] * H
    if not lo < hi:
        sys.exit(f"repose.py: the pile ({H * 1e3:.3g} mm high) is too low for --toe {toe} and --window {window[1]}")
    sector_of = np.minimum((phi / (2 * np.pi) * sectors).astype(int), sectors - 1)

    angles, profiles = [], []
    for s in range(sectors):
        mine = sector_of == s
        h = profile(r[mine], top[mine], bin_width, n_bins)
        profiles.append(h)
        k = flank_bins(h, lo, hi)
        if len(k) < 3:
            continue
        b = fit_slope(centres_r[k], h[k])
        angles.append(math.degrees(math.atan(-b)))
    if not angles:
        sys.exit("repose.py: no sector has three flank bins: the pile is too small or too flat "
                 "for this --bin and --window")
    angles = np.array(angles)
    return {
        "floor": float(z0), "height": H, "axis": axis, "bin_width": bin_width,
        "mean_radius": float(np.mean(radii)), "angles": angles,
        "angle": float(angles.mean()),
        "spread": float(angles.std(ddof=1)) if len(angles) > 1 else float("nan"),
        "stderr": float(angles.std(ddof=1) / math.sqrt(len(angles))) if len(angles) > 1 else float("nan"),
        "median": float(np.median(angles)),
        "profile_r": centres_r, "profile_h": pooled_profile(profiles),
        "window": (lo, hi), "particles": len(radii),
    }


def pooled_profile(profiles):
    """Mean over sectors of each bin's height, nan where every sector's bin is empty."""
    p = np.array(profiles)
    counts = np.sum(np.isfinite(p), axis=0)
    sums = np.nansum(p, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def run_info(outdir, material):
    """scenario name, model, mu_r, surface energy and wall time from run.json (blanks if absent)."""
    try:
        with open(os.path.join(outdir, "run.json")) as f:
            run = json.load(f)
    except (OSError, ValueError):
        return "", "", "", "", "", "", ""
    sc = run.get("scenario", {})
    contact = sc.get("contact", {})
    parts = [m for m in (contact.get("rolling", "none"), contact.get("cohesion", "none")) if m != "none"]
    model = "+".join(parts) if parts else "none"
    mats = sc.get("materials", {})
    if material is None:
        dense = [k for k, v in mats.items() if v.get("density", 0) > 0]
        material = dense[0] if len(dense) == 1 else None
    mat = mats.get(material, {}) if material else {}
    name = os.path.splitext(os.path.basename(run.get("scenario_file", "")))[0]
    wall = run.get("performance", {}).get("wall_time_s", "")
    seed = sc.get("simulation", {}).get("seed", "")
    dt = sc.get("simulation", {}).get("dt", "")
    return name, model, mat.get("mu_r", ""), mat.get("surface_energy", ""), wall, seed, dt


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--sectors", type=int, default=8, help="azimuthal sectors (default 8)")
    ap.add_argument("--bin", type=float, default=1.0, help="radial bin width in mean diameters (default 1)")
    ap.add_argument("--window", type=float, nargs=2, default=(0.2, 0.8), metavar=("LO", "HI"),
                    help="flank: bins with height in [LO H, HI H] (default 0.2 0.8)")
    ap.add_argument("--toe", type=float, default=1.5,
                    help="flank: only bins at least this many mean diameters high (default 1.5)")
    ap.add_argument("--axis", type=float, nargs=2, metavar=("X", "Y"), help="pile axis (default: found)")
    ap.add_argument("--floor", type=float, help="floor level z (default: lowest sphere bottom)")
    ap.add_argument("--material", help="material whose mu_r and surface_energy go in the CSV row")
    ap.add_argument("--label", help="scenario column of the CSV row (default: the scenario file's name)")
    ap.add_argument("--profile", action="store_true", help="print the pooled h(r)")
    ap.add_argument("--csv", help="append a row to this CSV file")
    a = ap.parse_args()
    if a.sectors < 1 or a.bin <= 0 or not (0 <= a.window[0] < a.window[1] <= 1):
        ap.error("need --sectors >= 1, --bin > 0 and 0 <= LO < HI <= 1")

    frame = last_frame(a.outdir)
    centres, radii = read_spheres(frame)
    m = measure(centres, radii, a.sectors, a.bin, a.window, a.toe, a.axis, a.floor)

    print(f"frame: {frame} ({m['particles']} spheres, mean radius {m['mean_radius'] * 1e3:.3g} mm)")
    print(f"floor z = {m['floor']:.5g} m, pile height H = {m['height'] * 1e3:.4g} mm "
          f"({m['height'] / (2 * m['mean_radius']):.3g} diameters), axis ({m['axis'][0]:.4g}, {m['axis'][1]:.4g}) m")
    print(f"flank: h in [{m['window'][0] * 1e3:.3g}, {m['window'][1] * 1e3:.3g}] mm, bins of {m['bin_width'] * 1e3:.3g} mm")
    if a.profile:
        print("   r_mm   h_mm (mean over sectors of the highest top per bin)")
        for rr, hh in zip(m["profile_r"], m["profile_h"]):
            if np.isfinite(hh):
                print(f"  {rr * 1e3:6.1f} {hh * 1e3:6.2f}")
    print("sector angles (deg): " + " ".join(f"{x:.1f}" for x in m["angles"]))
    print(f"angle of repose: {m['angle']:.2f} deg, spread (sd over {len(m['angles'])} sectors) "
          f"{m['spread']:.2f} deg, standard error {m['stderr']:.2f} deg, median {m['median']:.2f} deg")

    if a.csv:
        name, model, mu_r, gamma, wall, seed, dt = run_info(a.outdir, a.material)
        row = [a.label or name, model, mu_r, gamma, m["particles"], f"{m['angle']:.2f}", f"{m['spread']:.2f}",
               f"{wall:.1f}" if isinstance(wall, (int, float)) else wall, seed, dt]
        new = not os.path.exists(a.csv) or os.path.getsize(a.csv) == 0
        if not new:
            with open(a.csv) as f:
                header = f.readline().strip()
            if header != ",".join(CSV_COLUMNS):
                sys.exit(f"repose.py: {a.csv} has another header ({header}); not appending")
        with open(a.csv, "a") as f:
            if new:
                f.write(",".join(CSV_COLUMNS) + "\n")
            f.write(",".join(str(x) for x in row) + "\n")


if __name__ == "__main__":
    main()
