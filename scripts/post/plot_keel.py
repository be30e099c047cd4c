#!/usr/bin/python3
"""Filtered keel reaction over time for several runs: the paper's Figs 12-13 (eqs 45-47).

The keel is one wall (default 'keel': examples/keel.toml joins its two flanks with
``body = "keel"``) or a wall group; its series.csv columns ``keel_fy`` and ``keel_fx`` are the
vertical and horizontal forces the particles exert on it, F_ky = F_ly + F_ry (eq 45) and
F_kx = F_lx + F_rx (eq 46), each contact counted once (at the tip, where the flanks meet, too).  Both are smoothed with the
rectangular filter of width tau (eq 47, scripts/post/filter.py: time-weighted mean over
[t - tau/2, t + tau/2], window truncated at the stage's ends) over the rows of one stage.

Writes
  -o FILE          filtered F_ky against the time since the stage start, one curve per run,
                   with the raw F_ky drawn faintly behind it (Fig 12); the format follows the
                   extension (.png, .pdf, .svg);
  --relative FILE  each run's filtered F_ky divided by the first run's on a common time grid
                   (the first run's sample times inside every run's time span; the others
                   interpolated linearly), with the ratio of the means dashed (Fig 13).  Where
                   the reference's |filtered F_ky| is below --min-ref times its maximum (e.g.
                   before the keel touches the bed) the ratio is left out.
  -o DIR           when DIR is an existing directory or ends with '/' (then created): both
                   figures, as DIR/GROUP_absolute.png and DIR/GROUP_relative.png.
and prints, per run: the mean filtered F_ky, its ratio to the first run's, and the mean and
standard deviation of the filtered F_kx (time-weighted over the stage, or over
[--from, --to] seconds since the stage start).

Usage
  plot_keel.py OUTDIR1 OUTDIR2 ... [--labels 'E=1e6' 'E=1e8' ...] [--group keel]
               [--tau 0.01] [--stage penetrate] [--from S] [--to S] [--min-ref 0.05]
               [--no-raw] -o FILE [--relative FILE]
  plot_keel.py OUTDIR1 OUTDIR2 ... -o DIR/

Importable: keel_series(outdir, group, stage) and keel_summary(outdir, group, tau, stage, ...)
return the arrays and the means (see their docstrings).
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from filter import rect_filter, time_mean, time_std  # noqa: E402
from postio import PostError, read_run_json, read_series, run_cli, stage_start  # noqa: E402


def keel_series(outdir, group="keel", stage="penetrate"):
    """Raw keel reaction of one run: dict with ``t`` (s since the stage start), ``time``
    (simulation time), ``fy``, ``fx`` (N, force of the particles on the group), ``stage_start``.
    stage None takes every row (t is then the simulation time)."""
    if not os.path.isdir(outdir):
        raise PostError(f"{outdir}: no such directory (expected a run's output directory "
                        "with series.csv)")
    s = read_series(outdir)
    mask = s.stage_mask(stage)
    for comp in ("fx", "fy"):
        if f"{group}_{comp}" not in s:
            raise PostError(f"{s.path}: no column '{group}_{comp}' (walls and groups in this "
                            f"series: {', '.join(s.wall_names()) or 'none'}; choose one with "
                            "--group, or define output.groups in the scenario)")
    start = stage_start(outdir, s, stage)
    time = s["time"][mask]
    out = {"outdir": outdir, "series": s.path, "stage": stage, "group": group,
           "stage_start": start, "time": time, "t": time - start,
           "fy": s[f"{group}_fy"][mask], "fx": s[f"{group}_fx"][mask]}
    _check_group(outdir, s, mask, group, out)
    return out


def _check_group(outdir, s, mask, group, out):
    """If run.json defines the group, record its members and whether the group's columns are
    their sum (eqs 45-46); a mismatch is reported on stderr, not fatal."""
    run = read_run_json(outdir)
    groups = (((run or {}).get("scenario") or {}).get("output") or {}).get("groups") or {}
    members = groups.get(group)
    out["members"] = list(members) if members else None
    if not members or not all(f"{m}_fy" in s for m in members):
        return
    for comp in ("fx", "fy"):
        total = sum(s[f"{m}_{comp}"][mask] for m in members)
        scale = max(1e-12, float(np.max(np.abs(out[comp]))) if len(out[comp]) else 1.0)
        if np.max(np.abs(total - out[comp])) > 1e-6 * scale:
            print(f"warning: {s.path}: {group}_{comp} differs from the sum of "
                  f"{' + '.join(m + '_' + comp for m in members)}", file=sys.stderr)


def keel_summary(outdir, group="keel", tau=0.01, stage="penetrate", t_from=None, t_to=None):
    """Filtered keel reaction of one run and its statistics.

    Returns keel_series(...)'s dict plus: ``tau``, ``fy_filtered``, ``fx_filtered`` (eq 47 over
    the stage's rows), ``mean_fy``, ``mean_fx``, ``std_fx``, ``std_fy``, ``max_fy``
    (time-weighted over [t_from, t_to] s since the stage start, default the whole stage, of
    the *filtered* series), ``mean_fy_raw``, ``mean_fx_raw``, ``std_fx_raw`` (same, of the raw
    series), ``duration`` and ``n_samples``.
    """
    d = keel_series(outdir, group, stage)
    t = d["t"]
    d["tau"] = tau
    d["fy_filtered"] = rect_filter(t, d["fy"], tau)
    d["fx_filtered"] = rect_filter(t, d["fx"], tau)
    a = t[0] if t_from is None else t_from
    b = t[-1] if t_to is None else t_to
    inside = (t >= a) & (t <= b)
    if not inside.any() or not b >= a:
        raise PostError(f"{d['series']}: no samples between {a:g} and {b:g} s after the start of "
                        f"stage '{stage}' (the stage's samples span {t[0]:g} .. {t[-1]:g} s)")
    d["t_from"], d["t_to"] = a, b
    d["mean_fy"] = time_mean(t, d["fy_filtered"], a, b)
    d["mean_fx"] = time_mean(t, d["fx_filtered"], a, b)
    d["std_fx"] = time_std(t, d["fx_filtered"], a, b)
    d["std_fy"] = time_std(t, d["fy_filtered"], a, b)
    d["max_fy"] = float(np.max(d["fy_filtered"][inside]))
    d["mean_fy_raw"] = time_mean(t, d["fy"], a, b)
    d["mean_fx_raw"] = time_mean(t, d["fx"], a, b)
    d["std_fx_raw"] = time_std(t, d["fx"], a, b)
    d["duration"] = float(t[-1] - t[0])
    d["n_samples"] = int(len(t))
    return d


def relative_curves(summaries, min_ref=0.05):
    """Common grid and each run's filtered F_ky over the first run's.

    Grid: the first run's times inside [max of the runs' first t, min of their last t].
    Returns (grid, [ratio arrays]); ratio is NaN where |reference| < min_ref * max|reference|."""
    ref = summaries[0]
    lo = max(s["t"][0] for s in summaries)
    hi = min(s["t"][-1] for s in summaries)
    if not hi > lo:
        raise PostError("the runs' stage time spans do not overlap: "
                        + "; ".join(f"{s['outdir']}: {s['t'][0]:g} .. {s['t'][-1]:g} s"
                                    for s in summaries))
    sel = (ref["t"] >= lo) & (ref["t"] <= hi)
    grid = ref["t"][sel]
    ref_f = ref["fy_filtered"][sel]
    floor = min_ref * float(np.max(np.abs(ref_f))) if len(ref_f) else 0.0
    ratios = []
    for s in summaries:
        f = np.interp(grid, s["t"], s["fy_filtered"])
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(np.abs(ref_f) > floor, f / ref_f, np.nan)
        ratios.append(r)
    return grid, ratios


def output_paths(output, relative, group):
    """The files main() writes: (Fig 12 path, Fig 13 path or None), from -o and --relative.
    -o naming an existing directory, or ending with '/' (created here), gets both figures as
    GROUP_absolute.png and GROUP_relative.png; otherwise -o is Fig 12's file and --relative,
    when given, Fig 13's.  Raises PostError for a directory that does not exist."""
    if output.endswith(("/", os.sep)) or os.path.isdir(output):
        if relative:
            raise PostError(f"-o {output} is a directory, which receives both figures: "
                            "--relative names a file and needs -o FILE")
        if os.path.exists(output) and not os.path.isdir(output):
            raise PostError(f"-o {output}: ends with '/' but names a file, not a directory")
        if not os.path.isdir(output):
            parent = os.path.dirname(os.path.abspath(output.rstrip("/" + os.sep)))
            if not os.path.isdir(parent):
                raise PostError(f"{parent}: no such directory (for the output directory '{output}')")
            os.makedirs(output, exist_ok=True)
        return (os.path.join(output, f"{group}_absolute.png"), os.path.join(output, f"{group}_relative.png"))
    for path in (output, relative):
        if path is None:
            continue
        parent = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(parent):
            raise PostError(f"{parent}: no such directory for the output file '{path}'")
    if relative and os.path.abspath(relative) == os.path.abspath(output):
        raise PostError(f"-o and --relative both name {output}: give the two figures two files")
    return output, relative


def _plot(summaries, labels, abs_path, rel_path, show_raw, min_ref):
    """Draws Fig 12 into abs_path and, when rel_path is not None, Fig 13 into rel_path;
    returns the paths written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stage = summaries[0]["stage"]
    xlabel = f"time since the start of stage '{stage}' (s)" if stage else "time (s)"
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]

    fig, ax = plt.subplots(figsize=(8, 4.8))
    lo, hi = np.inf, -np.inf
    for k, (s, lab) in enumerate(zip(summaries, labels)):
        c = colors[k % len(colors)]
        if show_raw:
            ax.plot(s["t"], s["fy"], color=c, lw=0.4, alpha=0.25)
            q = np.percentile(s["fy"], [0.5, 99.5])
            lo, hi = min(lo, q[0]), max(hi, q[1])
        ax.plot(s["t"], s["fy_filtered"], color=c, lw=1.6,
                label=f"{lab} (mean {s['mean_fy']:.3g} N)")
        lo, hi = min(lo, np.min(s["fy_filtered"])), max(hi, np.max(s["fy_filtered"]))
    if np.isfinite(lo) and hi > lo:
        pad = 0.05 * (hi - lo)
        ax.set_ylim(lo - pad, hi + pad)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$F_{ky}$ (N)")
    ax.set_title(f"vertical keel reaction, rectangular filter tau = {summaries[0]['tau']:g} s"
                 + (" (raw faint)" if show_raw else ""))
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(abs_path, dpi=150)
    plt.close(fig)
    if rel_path is None:
        return [abs_path]

    grid, ratios = relative_curves(summaries, min_ref)
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for k, (s, lab, r) in enumerate(zip(summaries, labels, ratios)):
        c = colors[k % len(colors)]
        mean_ratio = s["mean_fy"] / summaries[0]["mean_fy"] if summaries[0]["mean_fy"] else np.nan
        ax.plot(grid, r, color=c, lw=1.4, label=f"{lab} (ratio of means {mean_ratio:.3g})")
        if np.isfinite(mean_ratio):
            ax.axhline(mean_ratio, color=c, lw=0.8, ls="--")
    ax.set_xlim(grid[0], grid[-1])
    finite = np.concatenate([r[np.isfinite(r)] for r in ratios])
    if len(finite):
        # a reference close to zero makes spikes: scale the axis to the bulk of the ratios
        lo, hi = min(0.0, np.percentile(finite, 1)), np.percentile(finite, 99)
        if hi > lo:
            ax.set_ylim(lo, lo + 1.15 * (hi - lo))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(rf"$F_{{ky}} / F_{{ky}}$({labels[0]})")
    ax.set_title(f"vertical keel reaction relative to {labels[0]} (filtered, tau = "
                 f"{summaries[0]['tau']:g} s)")
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(rel_path, dpi=150)
    plt.close(fig)
    return [abs_path, rel_path]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("outdirs", nargs="+", help="run output directories (the first is the reference)")
    p.add_argument("--labels", nargs="+", help="one label per run (default: directory names)")
    p.add_argument("--group", default="keel", help="wall or wall group (default keel)")
    p.add_argument("--tau", type=float, default=0.01, help="filter width, s (default 0.01, eq 47)")
    p.add_argument("--stage", default="penetrate",
                   help="stage to analyse (default penetrate; 'all' for every row)")
    p.add_argument("--from", dest="t_from", type=float,
                   help="start of the averaging interval, s since the stage start")
    p.add_argument("--to", dest="t_to", type=float,
                   help="end of the averaging interval, s since the stage start")
    p.add_argument("--min-ref", type=float, default=0.05,
                   help="relative plot: skip where |reference| < this fraction of its max")
    p.add_argument("--no-raw", action="store_true", help="do not draw the raw F_ky")
    p.add_argument("-o", "--output", required=True, metavar="PATH",
                   help="file for the filtered F_ky plot (Fig 12; format from the extension), or a "
                        "directory (existing, or ending with '/') for both plots as "
                        "GROUP_absolute.png and GROUP_relative.png")
    p.add_argument("--relative", metavar="FILE",
                   help="with -o FILE: also write the plot relative to the first run (Fig 13) here")
    a = p.parse_args(argv)
    if a.tau < 0:
        p.error("--tau must be >= 0")
    labels = a.labels or [os.path.basename(os.path.normpath(d)) for d in a.outdirs]
    if len(labels) != len(a.outdirs):
        p.error(f"--labels has {len(labels)} entries for {len(a.outdirs)} directories")
    stage = None if a.stage == "all" else a.stage
    summaries = [keel_summary(d, a.group, a.tau, stage, a.t_from, a.t_to) for d in a.outdirs]
    abs_path, rel_path = output_paths(a.output, a.relative, a.group)
    paths = _plot(summaries, labels, abs_path, rel_path, not a.no_raw, a.min_ref)

    ref = summaries[0]["mean_fy"]
    print(f"keel group '{a.group}', stage '{a.stage}', tau = {a.tau:g} s, averaged over "
          f"[{summaries[0]['t_from']:g}, {summaries[0]['t_to']:g}] s of the stage "
          "(time-weighted means of the filtered series)")
    w = max(5, max(len(l) for l in labels))
    print(f"{'run':<{w}}  {'samples':>7}  {'mean F_ky (N)':>14}  {'ratio':>7}  "
          f"{'mean F_kx (N)':>14}  {'std F_kx (N)':>13}  {'max F_ky (N)':>13}")
    for s, lab in zip(summaries, labels):
        ratio = s["mean_fy"] / ref if ref else float("nan")
        print(f"{lab:<{w}}  {s['n_samples']:>7d}  {s['mean_fy']:>14.6g}  {ratio:>7.3f}  "
              f"{s['mean_fx']:>14.6g}  {s['std_fx']:>13.6g}  {s['max_fy']:>13.6g}")
    for path in paths:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    run_cli(main)
