#!/usr/bin/python3
"""Rectangular (moving-average) filter of width tau over a series.csv column: the paper's eq 47.

The paper smooths the keel reaction F_ky(t), F_kx(t) (eqs 45-46) with a rectangular filter of
width tau = 0.01 s before plotting it (Figs 12-13):

    F_filtered(t) = (1 / tau) * integral of F(t') dt' over [t - tau/2, t + tau/2]

Convention (what :func:`rect_filter` computes)
----------------------------------------------
* Centred window W(t) = [t - tau/2, t + tau/2].
* Time-weighted mean, not a count of samples: the samples are joined by straight lines
  (piecewise-linear interpolation) and that polyline is integrated exactly over the window
  (trapezoids, with the window's edges interpolated inside their sample intervals), then
  divided by the window's length.  So non-uniform sampling is handled (a dense burst of samples
  does not outweigh a sparse stretch), the result varies continuously with t, and it is exact
  for any signal that is linear between samples: a linear ramp comes out unchanged, for every
  sampling.  For a smooth signal the only error against the continuous filter is the
  interpolation error, O((omega h)^2) relative for a sine of angular frequency omega sampled
  every h.
* Ends (``ends='truncate'``, the default): within tau/2 of the first or last sample the window
  is cut to the data, W = [max(t - tau/2, t_first), min(t + tau/2, t_last)], and the mean is
  taken over that shorter window (so a constant stays constant up to the ends, while a ramp is
  pulled toward the interior there: at t_first the value is the ramp's value at
  t_first + tau/4).  ``ends='nan'`` instead gives NaN wherever the full window does not fit.
* Output at the sample times themselves (or at any times ``at`` inside the data).
* tau = 0 returns the samples unchanged; duplicated sample times are allowed (a jump).

Command line
------------
    filter.py OUTDIR/series.csv --column keel_fy --tau 0.01 [--stage penetrate]
              [--relative] [--ends truncate|nan] [-o out.csv]

OUTDIR itself may be given instead of the csv.  Writes a csv with columns ``time,value,filtered``
(to stdout without -o).  With --stage only that stage's rows are filtered (the window never
reaches into the neighbouring stage); --relative writes the time since the stage start
(run.json's start_s) instead of the simulation time.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from postio import PostError, read_series, run_cli, stage_start  # noqa: E402


def _cumulative(t, y):
    """C_k = integral of the sample polyline from t_0 to t_k."""
    return np.concatenate(([0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))))


def _integral_to(a, t, y, c):
    """Integral of the polyline through (t, y) from t_0 to each a (a inside [t_0, t_-1])."""
    n = len(t)
    k = np.clip(np.searchsorted(t, a, side="right") - 1, 0, n - 2)
    h = t[k + 1] - t[k]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(h > 0, (a - t[k]) / np.where(h > 0, h, 1.0), 0.0)
    ya = y[k] + frac * (y[k + 1] - y[k])
    return c[k] + (a - t[k]) * 0.5 * (y[k] + ya)


def rect_filter(t, y, tau, at=None, ends="truncate"):
    """Eq 47: time-weighted mean of y over the centred window [t - tau/2, t + tau/2].

    t: sample times, non-decreasing; y: samples (same length); tau: window width (s, >= 0);
    at: times to evaluate at (default: the sample times t), each within [t[0], t[-1]];
    ends: 'truncate' (window cut to the data) or 'nan' (NaN where the full window does not fit).
    See the module docstring for the convention.  Returns a float array shaped like ``at``.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape:
        raise ValueError(f"t and y must be 1-d arrays of one length (got {t.shape}, {y.shape})")
    if len(t) == 0:
        raise ValueError("no samples to filter")
    if not np.all(np.isfinite(t)) or not np.all(np.isfinite(y)):
        bad = int(np.argmax(~(np.isfinite(t) & np.isfinite(y))))
        raise ValueError(f"non-finite sample at index {bad} (t = {t[bad]}, y = {y[bad]})")
    if np.any(np.diff(t) < 0):
        raise ValueError("sample times must be non-decreasing")
    if not (tau >= 0) or not np.isfinite(tau):
        raise ValueError(f"tau must be a finite number >= 0 (got {tau})")
    if ends not in ("truncate", "nan"):
        raise ValueError(f"ends must be 'truncate' or 'nan' (got {ends!r})")
    x = t.copy() if at is None else np.asarray(at, dtype=float)
    t0, t1 = t[0], t[-1]
    if at is not None and (np.any(x < t0 - 1e-12 * max(1.0, abs(t0)))
                           or np.any(x > t1 + 1e-12 * max(1.0, abs(t1)))):
        raise ValueError(f"evaluation times must lie within the data [{t0}, {t1}]")
    if len(t) == 1 or t1 == t0:
        return np.full(x.shape, float(np.mean(y)))
    if tau == 0:
        return np.interp(x, t, y)
    c = _cumulative(t, y)
    lo = np.maximum(x - 0.5 * tau, t0)
    hi = np.minimum(x + 0.5 * tau, t1)
    width = hi - lo
    out = (_integral_to(hi, t, y, c) - _integral_to(lo, t, y, c)) / np.where(width > 0, width, 1.0)
    out = np.where(width > 0, out, np.interp(x, t, y))
    if ends == "nan":
        slack = 1e-9 * tau
        out = np.where((x - 0.5 * tau < t0 - slack) | (x + 0.5 * tau > t1 + slack), np.nan, out)
    return out


def time_mean(t, y, t_from=None, t_to=None):
    """Time-weighted (trapezoid) mean of the polyline through (t, y) over [t_from, t_to]
    (default: all of it), ignoring NaN samples."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    if len(t) == 0:
        return float("nan")
    a = t[0] if t_from is None else max(t_from, t[0])
    b = t[-1] if t_to is None else min(t_to, t[-1])
    if len(t) == 1 or not b > a:
        return float(np.mean(y[(t >= a) & (t <= b)])) if np.any((t >= a) & (t <= b)) else float("nan")
    c = _cumulative(t, y)
    return float((_integral_to(np.array([b]), t, y, c) - _integral_to(np.array([a]), t, y, c))[0]
                 / (b - a))


def time_std(t, y, t_from=None, t_to=None):
    """Time-weighted standard deviation: sqrt(time_mean((y - mean)^2)) over the same interval."""
    m = time_mean(t, y, t_from, t_to)
    return float(np.sqrt(max(time_mean(t, (np.asarray(y, dtype=float) - m) ** 2, t_from, t_to), 0.0)))


def filter_column(path, column, tau, stage=None, ends="truncate"):
    """Read series.csv (or OUTDIR), select ``stage``'s rows, filter ``column``.
    Returns (series, time, value, filtered)."""
    s = read_series(path)
    mask = s.stage_mask(stage)
    t = s["time"][mask]
    y = s.column(column)[mask]
    try:
        f = rect_filter(t, y, tau, ends=ends)
    except ValueError as e:
        raise PostError(f"{s.path}: cannot filter column '{column}'"
                        f"{' in stage ' + repr(stage) if stage else ''}: {e}")
    return s, t, y, f


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                epilog="Filter convention: see the module docstring (time-weighted "
                                       "mean of the sample polyline; window truncated at the ends).")
    p.add_argument("series", help="OUTDIR/series.csv (or OUTDIR)")
    p.add_argument("--column", required=True, help="column to filter, e.g. keel_fy")
    p.add_argument("--tau", type=float, default=0.01, help="window width in s (default 0.01, eq 47)")
    p.add_argument("--stage", help="filter only this stage's rows (e.g. penetrate)")
    p.add_argument("--relative", action="store_true",
                   help="write time since the stage start (needs --stage)")
    p.add_argument("--ends", choices=["truncate", "nan"], default="truncate",
                   help="truncate the window at the data's ends (default) or write NaN there")
    p.add_argument("-o", "--output", help="output csv (default: stdout)")
    a = p.parse_args(argv)
    if a.tau < 0:
        p.error("--tau must be >= 0")
    if a.relative and not a.stage:
        p.error("--relative needs --stage")
    s, t, y, f = filter_column(a.series, a.column, a.tau, a.stage, a.ends)
    if a.relative:
        outdir = os.path.dirname(os.path.abspath(s.path))
        t = t - stage_start(outdir, s, a.stage)
    rows = "".join(f"{ti:.10g},{yi:.10g},{fi:.10g}\n" for ti, yi, fi in zip(t, y, f))
    text = "time,value,filtered\n" + rows
    if a.output:
        try:
            with open(a.output, "w") as fh:
                fh.write(text)
        except OSError as e:
            raise PostError(f"{a.output}: cannot write the output csv ({e})")
        print(f"{a.output}: {len(t)} rows, column '{a.column}' filtered with tau = {a.tau:g} s",
              file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    run_cli(main)
