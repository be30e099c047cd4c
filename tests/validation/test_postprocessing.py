#!/usr/bin/python3
"""Tests of demmat's post-processing scripts (scripts/post/): a standalone script, no pytest.

    /usr/bin/python3 tests/validation/test_postprocessing.py [--keep]

Exit status 0 when every check passes; otherwise 1, after printing each failure.  --keep leaves
the synthetic output directories (and the PNGs drawn from them) in place and prints where.

What it checks
--------------
The rectangular filter of eq 47 (scripts/post/filter.py, rect_filter: time-weighted mean of the
sample polyline over [t - tau/2, t + tau/2], window truncated at the ends) against analytic
results:
  * a constant stays the same constant everywhere, ends included (1e-12);
  * a linear ramp is unchanged in the interior (1e-12), and at the first sample equals the ramp
    at t_first + tau/4 (the documented truncated window);
  * sin(2 pi t / P) becomes G sin(2 pi t / P) in the interior with G = sin(pi tau/P)/(pi tau/P),
    for several tau (tau = P gives 0).  Tolerance (omega h)^2 / 8 with omega = 2 pi / P and h
    the largest sample spacing: that bounds the gap between a sine and the polyline through
    its samples, and an average cannot make it larger, so this is a rigorous bound (about
    2e-5 here); the fitted amplitude ratio is also checked against G;
  * a unit step (between two samples) becomes a linear ramp of width tau: pointwise within
    h/(2 tau) of the continuous result (the polyline ramps over one sample interval), and its
    10%-90% rise takes 0.8 tau within 2h;
  * non-uniform (random) sampling of a linear function gives the same values as uniform
    sampling and as the analytic window mean, ends included (1e-12); a non-uniformly sampled
    sine obeys the same bound as above with h its largest spacing;
  * ends='nan' blanks exactly the points whose full window leaves the data; tau = 0 returns the
    samples.
Then, on synthetic run directories it writes (series.csv with a 'settle' and a 'penetrate'
stage, wall and group force columns, a tracked particle; 2 particle frames .vtu + .pvd and 2
wall frames .vtp + .pvd written with the vtk python API; run.json):
  * keel_summary: mean_fy, mean_fx of the filtered keel reaction against hand-computed values
    (linear forces: the truncated-window filter keeps a linear function's mean), std_fx
    against its closed form (1e-3 relative, the trapezoid rule on the squared polyline), the
    settle rows not leaking in, and the group being the sum of its walls;
  * relative_curves: a run with doubled forces gives a ratio of 2;
  * each command-line script runs and writes non-empty PNG files (filter.py writes the csv
    expected), and bad input (missing column, empty stage, missing files) exits nonzero with
    a message naming the file and what was wanted.
The bench scripts' reports on synthetic inputs with known answers: bench/keel_force_report.py's
paired differences and their significance; bench/report.py on three repeats of both codes
(medians, ranges, largest memory, the ratio of the medians and the median of the run-by-run
ratios, which differ when the runs drift).
"""

import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
POST = os.path.join(ROOT, "scripts", "post")
sys.path.insert(0, POST)

from filter import rect_filter, time_mean, time_std  # noqa: E402
from plot_keel import keel_summary, relative_curves  # noqa: E402

FAILURES = []
PASSED = [0]


def check(cond, what):
    if cond:
        PASSED[0] += 1
    else:
        FAILURES.append(what)
        print(f"FAIL: {what}")


def max_abs(a):
    return float(np.max(np.abs(a))) if len(a) else 0.0


# ----------------------------------------------------------------------------------------------
# filter against analytic results

def test_constant():
    t = np.linspace(0.0, 1.0, 1001)
    for tau in (0.01, 0.1, 0.5, 3.0):
        f = rect_filter(t, np.full_like(t, 3.7), tau)
        check(max_abs(f - 3.7) < 1e-12, f"constant stays constant (tau={tau}): max error "
                                        f"{max_abs(f - 3.7):.3g}")


def interior(t, tau):
    return (t >= t[0] + tau / 2 - 1e-12) & (t <= t[-1] - tau / 2 + 1e-12)


def test_ramp():
    t = np.linspace(0.0, 1.0, 1001)
    y = 2.0 - 5.0 * t
    tau = 0.1
    f = rect_filter(t, y, tau)
    inn = interior(t, tau)
    check(max_abs((f - y)[inn]) < 1e-12, f"ramp unchanged in the interior: max error "
                                         f"{max_abs((f - y)[inn]):.3g}")
    check(abs(f[0] - (2.0 - 5.0 * (tau / 4))) < 1e-12,
          f"ramp at the first sample = ramp(t0 + tau/4) (truncated window): got {f[0]}")
    check(abs(f[-1] - (2.0 - 5.0 * (1.0 - tau / 4))) < 1e-12,
          f"ramp at the last sample = ramp(t1 - tau/4): got {f[-1]}")


def sine_check(t, P, tau, label):
    w = 2 * np.pi / P
    y = np.sin(w * t)
    f = rect_filter(t, y, tau)
    x = np.pi * tau / P
    gain = np.sin(x) / x
    h = float(np.max(np.diff(t)))
    tol = (w * h) ** 2 / 8
    inn = interior(t, tau)
    err = max_abs((f - gain * np.sin(w * t))[inn])
    check(err <= tol, f"{label}: sine P={P} tau={tau}: filtered = {gain:.6f} sin in the interior, "
                      f"max error {err:.3g} > tolerance {tol:.3g}")
    # fitted amplitude (least squares on sin and cos) against the gain
    A = np.column_stack([np.sin(w * t[inn]), np.cos(w * t[inn])])
    (a, b), *_ = np.linalg.lstsq(A, f[inn], rcond=None)
    amp = float(np.hypot(a, b))
    check(abs(amp - gain) <= tol, f"{label}: sine P={P} tau={tau}: fitted amplitude {amp:.7f}, "
                                  f"expected sin(pi tau/P)/(pi tau/P) = {gain:.7f} (tol {tol:.2g})")
    check(abs(b) <= tol, f"{label}: sine P={P} tau={tau}: the centred filter keeps the phase "
                         f"(cos coefficient {b:.3g})")


def test_sine():
    t = np.linspace(0.0, 0.5, 5001)   # h = 1e-4 s, as demmat's series_interval
    for tau in (0.01, 0.0123, 0.025, 0.05):
        sine_check(t, 0.05, tau, "uniform")


def test_step():
    h = 1e-3
    t = np.arange(0.0, 1.0 + h / 2, h)
    ts = 0.5003
    y = (t > ts).astype(float)
    tau = 0.1
    f = rect_filter(t, y, tau)
    exact = np.clip((t - (ts - tau / 2)) / tau, 0.0, 1.0)
    err = max_abs(f - exact)
    check(err <= h / (2 * tau) + 1e-12, f"step -> ramp of width tau: max error {err:.3g} > "
                                        f"h/(2 tau) = {h / (2 * tau):.3g}")
    # rise time 10% -> 90% = 0.8 tau
    t10 = np.interp(0.1, f, t)
    t90 = np.interp(0.9, f, t)
    check(abs((t90 - t10) - 0.8 * tau) <= 2 * h, f"step: 10-90% rise {t90 - t10:.4g} s, "
                                                 f"expected 0.8 tau = {0.8 * tau:.4g} s")
    check(np.all(f[t <= ts - tau / 2 - h] == 0) and np.all(np.abs(f[t >= ts + tau / 2 + h] - 1) < 1e-12),
          "step: 0 before t_s - tau/2 and 1 after t_s + tau/2")


def test_nonuniform():
    rng = np.random.default_rng(12345)
    tn = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, 398)]))
    tu = np.linspace(0.0, 1.0, 1001)
    a, b = 1.5, 0.7
    tau = 0.05
    at = np.linspace(0.0, 1.0, 257)
    fn = rect_filter(tn, a + b * tn, tau, at=at)
    fu = rect_filter(tu, a + b * tu, tau, at=at)
    lo = np.maximum(at - tau / 2, 0.0)
    hi = np.minimum(at + tau / 2, 1.0)
    exact = a + b * (lo + hi) / 2
    check(max_abs(fn - fu) < 1e-12, f"linear: non-uniform = uniform sampling, max difference "
                                    f"{max_abs(fn - fu):.3g}")
    check(max_abs(fn - exact) < 1e-12, f"linear: non-uniform = analytic window mean (ends "
                                       f"included), max error {max_abs(fn - exact):.3g}")
    # at the sample times themselves too
    f_self = rect_filter(tn, a + b * tn, tau)
    inn = interior(tn, tau)
    check(max_abs((f_self - (a + b * tn))[inn]) < 1e-12, "linear: non-uniform unchanged in the "
                                                         "interior at its own samples")
    # a burst of duplicate-dense samples must not change a time-weighted mean
    tb = np.sort(np.concatenate([tu, np.linspace(0.3, 0.31, 500)]))
    fb = rect_filter(tb, a + b * tb, tau, at=at)
    check(max_abs(fb - exact) < 1e-12, "linear: a dense burst of samples does not bias the mean")
    # sine on a non-uniform grid (random times; largest spacing about 3e-4 s)
    tn2 = np.sort(np.concatenate([[0.0, 0.5], rng.uniform(0.0, 0.5, 20000)]))
    sine_check(tn2, 0.05, 0.01, "non-uniform")


def test_ends_and_tau0():
    t = np.linspace(0.0, 1.0, 101)
    y = np.sin(7 * t)
    f = rect_filter(t, y, 0.1, ends="nan")
    inn = interior(t, 0.1)
    check(np.all(np.isnan(f[~inn])) and np.all(np.isfinite(f[inn])),
          "ends='nan': NaN exactly where the full window leaves the data")
    check(np.allclose(f[inn], rect_filter(t, y, 0.1)[inn], rtol=0, atol=1e-15),
          "ends='nan' and 'truncate' agree in the interior")
    check(np.array_equal(rect_filter(t, y, 0.0), y), "tau = 0 returns the samples")
    check(abs(time_mean(t, 2.0 + 3.0 * t) - 3.5) < 1e-12, "time_mean of 2 + 3t over [0, 1] = 3.5")
    check(abs(time_std(t, np.full_like(t, 4.0))) < 1e-12, "time_std of a constant = 0")


# ----------------------------------------------------------------------------------------------
# synthetic run directories

BASE = ["time", "step", "stage", "dt", "kinetic_energy", "rotational_energy", "contacts", "sliding",
        "max_overlap_ratio", "stiffness_scale"]
WALLS = ["floor", "front", "keel_left", "keel_right"]
GROUP = "keel"
PID = 3
T_START = 0.1      # penetrate stage start
H = 1e-3           # sample interval
T_END = 0.3


def synthetic_forces(t_rel, scale):
    """(left fy, right fy, left fx, right fx) of the synthetic keel, linear in t_rel."""
    return (scale * (1.0 + 10.0 * t_rel), scale * (0.5 + 5.0 * t_rel),
            scale * (-0.2 + 3.0 * t_rel), scale * (-0.2 + 1.0 * t_rel))


def write_series(path, scale, shift):
    n = int(round(T_END / H))
    cols = BASE[:]
    for w in WALLS + [GROUP]:
        cols += [f"{w}_{c}" for c in ("fx", "fy", "fz", "tx", "ty", "tz")]
    cols += [f"p{PID}_{c}" for c in ("x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz")]
    with open(path, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(cols)
        for k in range(n + 1):
            t = k * H
            stage = "settle" if t <= T_START + 1e-12 else "penetrate"
            row = {c: 0.0 for c in cols}
            row.update(time=f"{t:.6g}", step=k * 10, stage=stage, dt=1e-4, kinetic_energy=1e-3,
                       stiffness_scale=1.0)
            if stage == "penetrate":
                lfy, rfy, lfx, rfx = synthetic_forces(t - T_START, scale)
            else:   # large values that must not leak into the penetrate stage's filter
                lfy, rfy, lfx, rfx = 100.0, 100.0, 50.0, 50.0
            row.update(keel_left_fy=lfy, keel_right_fy=rfy, keel_left_fx=lfx, keel_right_fx=rfx,
                       keel_fy=lfy + rfy, keel_fx=lfx + rfx, floor_fy=-3.0)
            row.update({f"p{PID}_x": shift + 0.1 * t, f"p{PID}_y": 0.05 - 0.2 * t + t * t,
                        f"p{PID}_z": 0.005})
            wr.writerow([row[c] for c in cols])


def write_pvd(path, entries):
    with open(path, "w") as fh:
        fh.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
                 'byte_order="LittleEndian">\n  <Collection>\n')
        for t, f in entries:
            fh.write(f'    <DataSet timestep="{t!r}" group="" part="0" file="{f}"/>\n')
        fh.write("  </Collection>\n</VTKFile>\n")


def time_array(t):
    import vtk
    a = vtk.vtkDoubleArray()
    a.SetName("TIME")
    a.SetNumberOfTuples(1)
    a.SetValue(0, t)
    return a


def write_particles_vtu(path, t, centres, radii, force_sum):
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk
    g = vtk.vtkUnstructuredGrid()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(centres, dtype=float), deep=True))
    g.SetPoints(pts)
    for i in range(len(centres)):
        g.InsertNextCell(vtk.VTK_VERTEX, 1, [i])
    n = len(centres)
    arrays = {"id": np.arange(n, dtype=np.int64), "radius": radii, "velocity": np.zeros((n, 3)),
              "angular_velocity": np.zeros((n, 3)), "material": np.zeros(n, dtype=np.int32),
              "force_sum": force_sum, "contacts": np.ones(n, dtype=np.int32),
              "force": np.zeros((n, 3))}
    for name, arr in arrays.items():
        v = numpy_to_vtk(np.ascontiguousarray(arr), deep=True)
        v.SetName(name)
        g.GetPointData().AddArray(v)
    g.GetFieldData().AddArray(time_array(t))
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(path)
    w.SetInputData(g)
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    check(w.Write() == 1, f"vtk wrote {path}")


def write_walls_vtp(path, t, keel_y):
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk
    quads = [  # floor (plane y = 0), front (plane z = 0, faces the viewer), keel flanks
        [(-0.01, 0, -0.01), (0.11, 0, -0.01), (0.11, 0, 0.02), (-0.01, 0, 0.02)],
        [(-0.01, -0.01, 0), (0.11, -0.01, 0), (0.11, 0.15, 0), (-0.01, 0.15, 0)],
        [(0.05, keel_y, 0), (0.03, keel_y + 0.035, 0), (0.03, keel_y + 0.035, 0.01), (0.05, keel_y, 0.01)],
        [(0.05, keel_y, 0), (0.07, keel_y + 0.035, 0), (0.07, keel_y + 0.035, 0.01), (0.05, keel_y, 0.01)],
    ]
    p = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    polys = vtk.vtkCellArray()
    for q in quads:
        ids = [pts.InsertNextPoint(*v) for v in q]
        polys.InsertNextCell(len(ids), ids)
    p.SetPoints(pts)
    p.SetPolys(polys)
    for name, arr in (("wall_index", np.arange(4, dtype=np.int32)), ("force", np.zeros((4, 3))),
                      ("torque", np.zeros((4, 3)))):
        v = numpy_to_vtk(np.ascontiguousarray(arr), deep=True)
        v.SetName(name)
        p.GetCellData().AddArray(v)
    p.GetFieldData().AddArray(time_array(t))
    w = vtk.vtkXMLPolyDataWriter()
    w.SetFileName(path)
    w.SetInputData(p)
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    check(w.Write() == 1, f"vtk wrote {path}")


def make_outdir(path, scale=1.0, shift=0.0):
    os.makedirs(path)
    write_series(os.path.join(path, "series.csv"), scale, shift)
    rng = np.random.default_rng(7)
    xs, ys = np.meshgrid(np.linspace(0.01, 0.09, 9), np.linspace(0.01, 0.05, 5))
    centres = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.005)])
    radii = rng.uniform(0.003, 0.005, len(centres))
    frames, wframes = [], []
    for k, t in enumerate((0.0, 0.2)):
        f = scale * (0.0 if k == 0 else 1.0) * rng.uniform(0.0, 2.0, len(centres))
        write_particles_vtu(os.path.join(path, f"particles_{k:06d}.vtu"), t, centres, radii, f)
        write_walls_vtp(os.path.join(path, f"walls_{k:06d}.vtp"), t, 0.07 - 0.1 * t)
        frames.append((t, f"particles_{k:06d}.vtu"))
        wframes.append((t, f"walls_{k:06d}.vtp"))
    write_pvd(os.path.join(path, "particles.pvd"), frames)
    write_pvd(os.path.join(path, "walls.pvd"), wframes)
    run = {"scenario": {"walls": [{"name": "floor", "type": "plane"},
                                  {"name": "front", "type": "plane"},
                                  {"name": "keel_left", "type": "rectangle"},
                                  {"name": "keel_right", "type": "rectangle"}],
                        "output": {"groups": {GROUP: ["keel_left", "keel_right"]}}},
           "stages": [{"name": "settle", "start_s": 0.0, "end_s": T_START},
                      {"name": "penetrate", "start_s": T_START, "end_s": T_END}],
           "status": "completed"}
    with open(os.path.join(path, "run.json"), "w") as fh:
        json.dump(run, fh, indent=2)


def test_keel_summary(d1, d2):
    tau = 0.01
    s = keel_summary(d1, GROUP, tau, "penetrate")
    t0, t1 = H, T_END - T_START        # the stage's samples, in time since its start
    check(abs(s["t"][0] - t0) < 1e-9 and abs(s["t"][-1] - t1) < 1e-9,
          f"keel_summary: stage times {s['t'][0]:.6g} .. {s['t'][-1]:.6g}, expected {t0} .. {t1}")
    check(s["n_samples"] == int(round((T_END - T_START) / H)), f"keel_summary: {s['n_samples']} samples")
    # by hand: F_ky = (1 + 10 t) + (0.5 + 5 t) = 1.5 + 15 t; F_kx = -0.4 + 4 t (t since the
    # stage start).  The truncated-window filter of a linear function over [t0, t1] has the same
    # time mean as the function (its end corrections are antisymmetric): a + b (t0 + t1) / 2.
    mean_fy = 1.5 + 15.0 * (t0 + t1) / 2
    mean_fx = -0.4 + 4.0 * (t0 + t1) / 2
    check(abs(s["mean_fy"] - mean_fy) < 1e-9, f"keel_summary: mean_fy {s['mean_fy']!r}, by hand "
                                              f"{mean_fy!r}")
    check(abs(s["mean_fx"] - mean_fx) < 1e-9, f"keel_summary: mean_fx {s['mean_fx']!r}, by hand "
                                              f"{mean_fx!r}")
    check(abs(s["mean_fy_raw"] - mean_fy) < 1e-9, f"keel_summary: mean_fy_raw {s['mean_fy_raw']!r}")
    # std of the filtered ramp b*m(t): m = t inside, (t + t0 + tau/2)/2 and (t - tau/2 + t1)/2
    # within tau/2 of the ends.  With L = t1 - t0, e = tau/2:
    # var(m) = [ (2/3)(L/2 - e)^3 + (1/6)((L - e)^3 - (L - 2e)^3) ] / L
    L, e = t1 - t0, tau / 2
    var = ((2 / 3) * (L / 2 - e) ** 3 + (1 / 6) * ((L - e) ** 3 - (L - 2 * e) ** 3)) / L
    std_fx = 4.0 * np.sqrt(var)
    check(abs(s["std_fx"] - std_fx) < 1e-3 * std_fx, f"keel_summary: std_fx {s['std_fx']:.6g}, "
                                                      f"closed form {std_fx:.6g}")
    check(abs(s["std_fx_raw"] - 4.0 * L / np.sqrt(12)) < 1e-3 * 4.0 * L / np.sqrt(12),
          f"keel_summary: std_fx_raw {s['std_fx_raw']:.6g}, closed form b L / sqrt(12)")
    check(float(np.max(s["fy_filtered"])) < 50, "keel_summary: the settle rows (100 N) do not leak "
                                                "into the penetrate stage's filter")
    check(s["members"] == ["keel_left", "keel_right"], f"keel_summary: group members {s['members']}")
    s2 = keel_summary(d2, GROUP, tau, "penetrate")
    check(abs(s2["mean_fy"] / s["mean_fy"] - 2.0) < 1e-12, "keel_summary: doubled forces double mean_fy")
    grid, ratios = relative_curves([s, s2])
    ok = np.isfinite(ratios[1])
    check(ok.sum() > 0.9 * len(grid) and max_abs(ratios[1][ok] - 2.0) < 1e-12,
          "relative_curves: ratio of the doubled run is 2")
    check(max_abs(ratios[0][np.isfinite(ratios[0])] - 1.0) < 1e-12, "relative_curves: reference ratio 1")
    # averaging window
    s3 = keel_summary(d1, GROUP, tau, "penetrate", t_from=0.05, t_to=0.15)
    check(abs(s3["mean_fy"] - (1.5 + 15.0 * 0.1)) < 1e-9, f"keel_summary over [0.05, 0.15]: "
                                                          f"mean_fy {s3['mean_fy']!r}, by hand 3.0")


# ----------------------------------------------------------------------------------------------
# command lines

def run_script(name, *args):
    p = subprocess.run([sys.executable, os.path.join(POST, name), *map(str, args)],
                       capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def png_ok(path):
    if not os.path.isfile(path) or os.path.getsize(path) == 0:
        return False
    with open(path, "rb") as fh:
        return fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_cli(tmp, d1, d2):
    # filter.py
    out = os.path.join(tmp, "filtered.csv")
    rc, so, se = run_script("filter.py", os.path.join(d1, "series.csv"), "--column", "keel_fy",
                            "--tau", "0.01", "--stage", "penetrate", "-o", out)
    check(rc == 0, f"filter.py ran (rc {rc}): {se.strip()}")
    if rc == 0:
        with open(out) as fh:
            rows = list(csv.reader(fh))
        check(rows[0] == ["time", "value", "filtered"], f"filter.py header {rows[0]}")
        data = np.array(rows[1:], dtype=float)
        check(len(data) == int(round((T_END - T_START) / H)), f"filter.py wrote {len(data)} rows")
        ref = rect_filter(data[:, 0], data[:, 1], 0.01)
        check(max_abs(data[:, 2] - ref) < 1e-8 * max_abs(ref), "filter.py output = rect_filter")
        check(abs(data[0, 0] - (T_START + H)) < 1e-9, "filter.py writes simulation time")
    rc, so, se = run_script("filter.py", d1, "--column", "keel_fy", "--stage", "penetrate",
                            "--relative")
    check(rc == 0 and so.splitlines()[1].startswith("0.001,"),
          f"filter.py OUTDIR --relative to stdout: {so.splitlines()[1:2]} {se.strip()}")
    # errors
    rc, so, se = run_script("filter.py", d1, "--column", "nope_fy")
    check(rc != 0 and "nope_fy" in se and "series.csv" in se,
          f"filter.py: missing column -> clear error: rc {rc}, '{se.strip()}'")
    rc, so, se = run_script("filter.py", d1, "--column", "keel_fy", "--stage", "nosuch")
    check(rc != 0 and "nosuch" in se and "settle" in se,
          f"filter.py: empty stage -> clear error naming the stages: rc {rc}, '{se.strip()}'")
    missing = os.path.join(tmp, "missing_dir")
    rc, so, se = run_script("filter.py", missing, "--column", "keel_fy")
    check(rc != 0 and "missing_dir" in se and "Traceback" not in se,
          f"filter.py: missing file -> clear error: rc {rc}, '{se.strip()}'")

    # plot_bed.py
    for args, name in (((d1, "--time", 0.0), "bed0.png"),
                       ((d1, "--time", 0.19, "--fmax", 2.0), "bed1.png"),
                       ((d1, "--stage", "penetrate", "--time", 0.1), "bed_stage.png"),
                       ((d1, "--time", 0.2, "--plane", "xz", "--no-walls"), "bed_xz.png")):
        png = os.path.join(tmp, name)
        rc, so, se = run_script("plot_bed.py", *args, "-o", png)
        check(rc == 0 and png_ok(png), f"plot_bed.py {' '.join(map(str, args))}: rc {rc}, "
                                       f"png ok {png_ok(png)}: {se.strip()}")
    rc, so, se = run_script("plot_bed.py", d1, "--stage", "penetrate", "--time", 0.1, "-o",
                            os.path.join(tmp, "x.png"))
    check(rc == 0 and "particles_000001.vtu" in so, f"plot_bed.py --stage picks the frame at "
                                                    f"0.2 s: '{so.strip()}'")
    empty = os.path.join(tmp, "empty_run")
    os.makedirs(empty)
    rc, so, se = run_script("plot_bed.py", empty, "--time", 0, "-o", os.path.join(tmp, "y.png"))
    check(rc != 0 and "particles.pvd" in se and "Traceback" not in se,
          f"plot_bed.py: missing particles.pvd -> clear error: '{se.strip()}'")

    # plot_trajectories.py
    png = os.path.join(tmp, "traj.png")
    rc, so, se = run_script("plot_trajectories.py", d1, d2, "--particle", PID, "--axes", "x,y",
                            "--labels", "run A", "run B", "-o", png)
    check(rc == 0 and png_ok(png), f"plot_trajectories.py: rc {rc}, png ok {png_ok(png)}: {se.strip()}")
    png = os.path.join(tmp, "traj3.png")
    rc, so, se = run_script("plot_trajectories.py", d1, "--particle", PID, "--axes", "x,y,z",
                            "--stage", "penetrate", "--mm", "-o", png)
    check(rc == 0 and png_ok(png), f"plot_trajectories.py 3 axes, stage: rc {rc}: {se.strip()}")
    rc, so, se = run_script("plot_trajectories.py", d1, "--particle", 99, "-o", png)
    check(rc != 0 and "p99_x" in se and str(PID) in se,
          f"plot_trajectories.py: untracked particle -> clear error: '{se.strip()}'")

    # plot_keel.py: -o is the file written (Fig 12), --relative the file for Fig 13; a directory
    # (existing, or a name ending in '/') receives GROUP_absolute.png and GROUP_relative.png
    keel_dir = os.path.join(tmp, "keel_plots")
    os.makedirs(keel_dir)
    absolute, relative = os.path.join(keel_dir, "force.png"), os.path.join(keel_dir, "ratio.png")
    rc, so, se = run_script("plot_keel.py", d1, d2, "--labels", "E=1e6", "E=1e8", "--group", GROUP,
                            "--tau", 0.01, "--stage", "penetrate", "-o", absolute, "--relative", relative)
    check(rc == 0 and sorted(os.listdir(keel_dir)) == ["force.png", "ratio.png"]
          and png_ok(absolute) and png_ok(relative),
          f"plot_keel.py -o FILE --relative FILE wrote exactly those files: rc {rc}, "
          f"{sorted(os.listdir(keel_dir))}: {se.strip()}")
    check(f"wrote {absolute}" in so and f"wrote {relative}" in so, f"plot_keel.py names what it wrote: {so.strip()}")
    mean_fy = 1.5 + 15.0 * (H + T_END - T_START) / 2
    check(f"{mean_fy:.6g}" in so and "2.000" in so,
          f"plot_keel.py prints the means and the ratio: {so.strip()}")
    only = os.path.join(keel_dir, "only.png")
    rc, so, se = run_script("plot_keel.py", d1, d2, "--group", GROUP, "-o", only)
    check(rc == 0 and sorted(os.listdir(keel_dir)) == ["force.png", "only.png", "ratio.png"] and png_ok(only),
          f"plot_keel.py -o FILE alone writes FILE only: rc {rc}, {sorted(os.listdir(keel_dir))}: {se.strip()}")
    for target, made in ((keel_dir, keel_dir), (os.path.join(tmp, "new_plots") + "/", os.path.join(tmp, "new_plots"))):
        rc, so, se = run_script("plot_keel.py", d1, d2, "--group", GROUP, "-o", target)
        check(rc == 0 and png_ok(os.path.join(made, f"{GROUP}_absolute.png"))
              and png_ok(os.path.join(made, f"{GROUP}_relative.png")),
              f"plot_keel.py -o DIRECTORY ({target}) writes {GROUP}_absolute.png and {GROUP}_relative.png in it: "
              f"rc {rc}: {se.strip()}")
    missing = os.path.join(tmp, "no_such_dir", "keel.png")
    rc, so, se = run_script("plot_keel.py", d1, "--group", GROUP, "-o", missing)
    check(rc != 0 and "no_such_dir" in se and "Traceback" not in se,
          f"plot_keel.py: output in a missing directory -> clear error: '{se.strip()}'")
    rc, so, se = run_script("plot_keel.py", d1, "--group", "rudder", "-o", only)
    check(rc != 0 and "rudder_fx" in se and "keel" in se,
          f"plot_keel.py: missing group -> clear error: '{se.strip()}'")
    rc, so, se = run_script("plot_keel.py", d1, "--stage", "sail", "-o", only)
    check(rc != 0 and "sail" in se, f"plot_keel.py: empty stage -> clear error: '{se.strip()}'")


def test_keel_force_report(tmp):
    # bench/keel_force_report.py on a summary whose paired differences are known: demmat's
    # spring-direction rows are LAMMPS's x (1.1, 0.9, 1.0) (mean 0 %, sd 10 %: t = 0, not
    # significant), the paper's rule LAMMPS's x (0.5, 0.51, 0.49) (-50 +- 1 %: significant)
    path = os.path.join(tmp, "keel_force.csv")
    with open(path, "w") as fh:
        fh.write("seed,E,code,rule,mean_keel_fy_N,samples,wall_s\n")
        for seed, (f, cs, paper) in enumerate(((2.0, 1.1, 0.5), (3.0, 0.9, 0.51), (4.0, 1.0, 0.49)), start=1):
            fh.write(f"{seed},1e8,lammps,spring_direction,{f},10,1\n")
            fh.write(f"{seed},1e8,demmat,spring_direction,{f * cs},10,1\n")
            fh.write(f"{seed},1e8,demmat,slip_velocity,{f * paper},10,1\n")
    script = os.path.join(ROOT, "bench", "keel_force_report.py")
    p = subprocess.run([sys.executable, script, path], capture_output=True, text=True)
    lines = p.stdout.splitlines()
    cs_line = next((l for l in lines if "spring_direction (LAMMPS" in l), "")
    paper_line = next((l for l in lines if "slip_velocity" in l), "")
    check(p.returncode == 0 and "+0.0 +- 10.0 %" in cs_line and "not significant" in cs_line,
          f"keel_force_report.py: paired difference of the spring-direction rule: '{cs_line}' {p.stderr}")
    check("-50.0 +- 1.0 %" in paper_line and "(t = -86.60, significant" in paper_line,
          f"keel_force_report.py: paired difference of the paper's rule: '{paper_line}'")


def test_bench_report(tmp):
    # bench/report.py on repeated runs of both codes whose figures are known: 100 particles,
    # 10 steps a phase; LAMMPS takes 1.0, 3.0, 2.0 s in the settle phase (runs 1-3), demmat
    # 0.5, 1.2, 0.9 s. Medians: LAMMPS 2.0, demmat 0.9 (ratio of medians 0.45); run by run
    # 0.5, 0.4, 0.45 (median 0.45); the dense phase, LAMMPS 4, 4, 4 s against demmat 1, 2, 3 s:
    # ratio of medians 0.5, paired median 0.5, range 1000-3000 us. Run 3 is the .r3 files, run
    # 1 the unsuffixed ones, so a report that mixes the order up gets other numbers.
    work = os.path.join(tmp, "bench")
    os.makedirs(work)
    settle_lammps, dense_lammps = (1.0, 3.0, 2.0), (4.0, 4.0, 4.0)
    settle_demmat, dense_demmat = (0.5, 1.2, 0.9), (1.0, 2.0, 3.0)
    for k in range(3):
        suffix = "" if k == 0 else f".r{k + 1}"
        with open(os.path.join(work, f"lammps_t1{suffix}.log"), "w") as fh:
            fh.write(f"Loop time of {settle_lammps[k]} on 1 procs for 10 steps with 100 atoms\n")
            fh.write(f"Loop time of {dense_lammps[k]} on 1 procs for 10 steps with 100 atoms\n")
        with open(os.path.join(work, f"lammps_t1{suffix}.rss"), "w") as fh:
            fh.write(f"{10 * (k + 1)}\n")  # kB: the largest, 30 kB, is 307 B a particle
        run = os.path.join(work, f"demmat_verlet_t1{suffix}")
        os.makedirs(run)
        with open(os.path.join(run, "run.json"), "w") as fh:
            json.dump({"stages": [{"name": "settle", "wall_time_s": settle_demmat[k], "steps": 10},
                                  {"name": "dense", "wall_time_s": dense_demmat[k], "steps": 10}],
                       "derived": {"particles": 100},
                       "performance": {"peak_memory_per_particle_bytes": 500.0 + k, "pair_kernel": "AVX3"}}, fh)
    script = os.path.join(ROOT, "bench", "report.py")
    p = subprocess.run([sys.executable, script, work, "1"], capture_output=True, text=True)
    lines = p.stdout.splitlines()
    lammps_settle = next((line.split() for line in lines if line.startswith("LAMMPS verlet")), [])
    demmat = [line.split() for line in lines if line.startswith("demmat verlet")]
    check(p.returncode == 0 and len(demmat) == 2, f"report.py: two demmat rows: {p.stdout} {p.stderr}")
    if len(demmat) == 2:
        settle, dense = demmat
        # code (3 words) threads phase us ratio paired memory runs range
        check(settle[4:8] == ["settle", "900.0000", "0.45", "0.45"] and settle[-3:] == ["502", "3", "500.0000-1200.0000"],
              f"report.py: demmat's settle row (median 900 us, 0.45 both ways, 3 runs): {settle}")
        check(dense[4:8] == ["dense", "2000.0000", "0.50", "0.50"] and dense[-1] == "1000.0000-3000.0000",
              f"report.py: demmat's dense row (median 2000 us, 0.50): {dense}")
    check(lammps_settle[4:5] == ["2000.0000"] and lammps_settle[-3:] == ["307", "3", "1000.0000-3000.0000"],
          f"report.py: LAMMPS's settle row (median of three runs, largest memory): {lammps_settle}")
    # paired differs from the ratio of the medians where the runs drift: demmat's run 3 of the
    # settle phase at 1.8 s makes the medians 1.2 / 2.0 = 0.60, the runs 0.5, 0.4, 0.9 (0.50)
    with open(os.path.join(work, "demmat_verlet_t1.r3", "run.json")) as fh:
        doc = json.load(fh)
    doc["stages"][0]["wall_time_s"] = 1.8
    with open(os.path.join(work, "demmat_verlet_t1.r3", "run.json"), "w") as fh:
        json.dump(doc, fh)
    p = subprocess.run([sys.executable, script, work, "1"], capture_output=True, text=True)
    settle = next((line.split() for line in p.stdout.splitlines() if line.startswith("demmat verlet")), [])
    check(settle[4:8] == ["settle", "1200.0000", "0.60", "0.50"],
          f"report.py: ratio of the medians 0.60 and paired median 0.50 when the runs drift: {settle}")


def main():
    keep = "--keep" in sys.argv[1:]
    test_constant()
    test_ramp()
    test_sine()
    test_step()
    test_nonuniform()
    test_ends_and_tau0()
    tmp = tempfile.mkdtemp(prefix="demmat_post_test_")
    try:
        d1 = os.path.join(tmp, "run_a")
        d2 = os.path.join(tmp, "run_b")
        make_outdir(d1, 1.0, 0.0)
        make_outdir(d2, 2.0, 0.01)
        test_keel_summary(d1, d2)
        test_cli(tmp, d1, d2)
        test_keel_force_report(tmp)
        test_bench_report(tmp)
    finally:
        if keep:
            print(f"synthetic runs and PNGs kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    if FAILURES:
        print(f"{len(FAILURES)} check(s) failed, {PASSED[0]} passed")
        return 1
    print(f"all {PASSED[0]} checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
