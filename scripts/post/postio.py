"""Readers shared by demmat's post-processing scripts (scripts/post/).

What a run writes (``demmat run SCENARIO -o OUTDIR``) and what this module reads:

* ``OUTDIR/series.csv``: a header row, then one row per sample.  Columns ``time, step, stage,
  dt, kinetic_energy, ...``, then ``NAME_fx .. NAME_tz`` for each wall and wall group (the force
  and torque the particles exert on it, N and N m), then ``pID_x .. pID_wz`` per tracked
  particle.  ``stage`` is a string; every other column is read as a float.
  -> :func:`read_series` returns a :class:`Series`.
* ``OUTDIR/particles.pvd`` and ``OUTDIR/walls.pvd``: VTK collections listing one
  ``.vtu`` / ``.vtp`` file per frame with its time.  -> :func:`read_pvd`, :func:`nearest_frame`,
  :func:`read_particles_frame`, :func:`read_walls_frame`.
* ``OUTDIR/run.json``: the resolved scenario and, under ``"stages"``, each stage's
  ``start_s``/``end_s``.  -> :func:`read_run_json`, :func:`stage_start`.

Every reader raises :class:`PostError` with a message that names the file and says what was
expected; the command-line scripts turn it into ``prog: error: ...`` and exit status 2
(:func:`run_cli`).

Python: Debian's /usr/bin/python3 with python3-numpy and python3-vtk9 (vtk is imported only
by the frame readers).
"""

import csv
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np


class PostError(Exception):
    """An input problem, reported to the user as one clear line."""


def run_cli(main, argv=None):
    """Run ``main(argv)``; report a PostError as ``prog: error: message`` and exit 2."""
    prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "post"
    try:
        rc = main(argv)
    except PostError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        sys.exit(2)
    sys.exit(rc or 0)


# ----------------------------------------------------------------------------------------------
# series.csv

def series_path(path):
    """Accept either an output directory or the series.csv file itself."""
    if os.path.isdir(path):
        path = os.path.join(path, "series.csv")
    if not os.path.isfile(path):
        raise PostError(f"{path}: no such file (expected a run's series.csv, written by "
                        "'demmat run SCENARIO -o OUTDIR')")
    return path


class Series:
    """Columns of a series.csv: ``s['time']`` is a float array, ``s['stage']`` a str array."""

    def __init__(self, path, header, columns):
        self.path = path
        self.header = header
        self.columns = columns

    def __len__(self):
        return len(self.columns["time"]) if "time" in self.columns else 0

    def __contains__(self, name):
        return name in self.columns

    def __getitem__(self, name):
        return self.column(name)

    def column(self, name):
        if name not in self.columns:
            raise PostError(f"{self.path}: no column '{name}' (expected one of: "
                            f"{_abbreviate(self.header)})")
        return self.columns[name]

    def stages(self):
        """Stage names in order of first appearance."""
        seen = []
        for s in self.columns.get("stage", []):
            if s not in seen:
                seen.append(s)
        return seen

    def stage_mask(self, stage):
        """Boolean row mask for ``stage`` (all rows when stage is None); error if it is empty."""
        n = len(self)
        if stage is None:
            if n == 0:
                raise PostError(f"{self.path}: has a header but no data rows")
            return np.ones(n, dtype=bool)
        if "stage" not in self.columns:
            raise PostError(f"{self.path}: no 'stage' column, cannot select stage '{stage}'")
        mask = self.columns["stage"] == stage
        if not mask.any():
            raise PostError(f"{self.path}: no rows in stage '{stage}' (stages present: "
                            f"{', '.join(self.stages()) or 'none'})")
        return mask

    def wall_names(self):
        """Names NAME having a NAME_fx column (walls and wall groups)."""
        return [h[:-3] for h in self.header if h.endswith("_fx")]

    def tracked_ids(self):
        out = []
        for h in self.header:
            if h.startswith("p") and h.endswith("_x") and h[1:-2].isdigit():
                out.append(int(h[1:-2]))
        return out


def _abbreviate(names, limit=40):
    names = list(names)
    if len(names) <= limit:
        return ", ".join(names)
    return ", ".join(names[:limit]) + f", ... ({len(names) - limit} more)"


def read_series(path):
    """Read OUTDIR/series.csv (or the csv path) into a :class:`Series`."""
    path = series_path(path)
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise PostError(f"{path}: empty file (expected a header row 'time,step,stage,...')")
        rows = [r for r in reader if r]
    if "time" not in header:
        raise PostError(f"{path}: no 'time' column in the header (expected 'time,step,stage,...', "
                        f"found '{','.join(header[:5])},...')")
    for k, r in enumerate(rows):
        if len(r) != len(header):
            raise PostError(f"{path}: data row {k + 1} (line {k + 2}) has {len(r)} fields, the "
                            f"header has {len(header)} (truncated file?)")
    columns = {}
    for j, name in enumerate(header):
        raw = [r[j] for r in rows]
        if name == "stage":
            columns[name] = np.array([s.strip() for s in raw], dtype=str)
            continue
        try:
            columns[name] = np.array([float(v) for v in raw], dtype=float)
        except ValueError as e:
            raise PostError(f"{path}: column '{name}' has a non-numeric value ({e})")
    t = columns["time"]
    if len(t) > 1 and np.any(np.diff(t) < 0):
        k = int(np.argmax(np.diff(t) < 0))
        raise PostError(f"{path}: time decreases at data row {k + 2} ({t[k]} -> {t[k + 1]}); "
                        "expected non-decreasing sample times")
    return Series(path, header, columns)


# ----------------------------------------------------------------------------------------------
# run.json

def read_run_json(outdir, required=False):
    """OUTDIR/run.json as a dict, or None when absent and not required."""
    path = os.path.join(outdir, "run.json") if os.path.isdir(outdir) else outdir
    if not os.path.isfile(path):
        if required:
            raise PostError(f"{path}: no such file (expected the run.json a run writes)")
        return None
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError) as e:
        raise PostError(f"{path}: not readable as JSON ({e})")


def stage_start(outdir, series, stage):
    """Start time (s) of ``stage``: run.json's ``stages[].start_s`` when listed, else the
    time of the stage's first sample in the series.  None stage -> 0 (absolute times)."""
    if stage is None:
        return 0.0
    mask = series.stage_mask(stage)
    run = read_run_json(outdir) if os.path.isdir(outdir) else None
    if run:
        for st in run.get("stages", []) or []:
            if st.get("name") == stage and "start_s" in st:
                return float(st["start_s"])
    return float(series["time"][mask][0])


def stage_intervals(outdir):
    """[(name, start_s, end_s)] from run.json, [] when unavailable."""
    run = read_run_json(outdir) if os.path.isdir(outdir) else None
    out = []
    for st in (run or {}).get("stages", []) or []:
        if "start_s" in st:
            out.append((st.get("name", "?"), float(st["start_s"]), float(st.get("end_s", np.inf))))
    return out


def stage_at(outdir, t):
    """Name of the stage running at time t (from run.json), or None."""
    for name, a, b in stage_intervals(outdir):
        if a <= t <= b + 1e-12:
            return name
    return None


# ----------------------------------------------------------------------------------------------
# pvd collections and frames

def read_pvd(path):
    """[(time, absolute file path)] sorted by time from a .pvd collection."""
    if not os.path.isfile(path):
        raise PostError(f"{path}: no such file (expected a VTK collection written by demmat run)")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise PostError(f"{path}: not valid XML ({e})")
    base = os.path.dirname(os.path.abspath(path))
    frames = []
    for ds in root.iter("DataSet"):
        f = ds.get("file")
        ts = ds.get("timestep")
        if f is None or ts is None:
            raise PostError(f"{path}: a <DataSet> lacks its 'file' or 'timestep' attribute")
        try:
            frames.append((float(ts), os.path.join(base, f)))
        except ValueError:
            raise PostError(f"{path}: timestep '{ts}' is not a number")
    if not frames:
        raise PostError(f"{path}: lists no <DataSet> frames")
    frames.sort(key=lambda p: p[0])
    return frames


def nearest_frame(frames, t):
    """(index, time, path) of the frame whose time is nearest t (earlier one on a tie)."""
    times = np.array([f[0] for f in frames])
    k = int(np.argmin(np.abs(times - t)))
    return k, frames[k][0], frames[k][1]


def _field_time(data):
    fd = data.GetFieldData()
    arr = fd.GetArray("TIME") if fd is not None else None
    if arr is None or arr.GetNumberOfTuples() < 1:
        return None
    return float(arr.GetTuple1(0))


def read_particles_frame(path):
    """A particles_NNNNNN.vtu frame as a dict of numpy arrays: ``points`` (n,3), ``time`` and
    each point-data array by name (``id``, ``radius``, ``force_sum``, ``velocity``, ...)."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    if not os.path.isfile(path):
        raise PostError(f"{path}: no such file (listed in particles.pvd)")
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    if g is None or g.GetPoints() is None:
        if g is not None and g.GetNumberOfPoints() == 0 and r.GetErrorCode() == 0:
            return {"points": np.zeros((0, 3)), "time": None, "radius": np.zeros(0),
                    "force_sum": np.zeros(0)}
        raise PostError(f"{path}: not readable as a VTK XML UnstructuredGrid with points")
    out = {"points": vtk_to_numpy(g.GetPoints().GetData()).astype(float).reshape(-1, 3),
           "time": _field_time(g)}
    pd = g.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        if a is not None and a.GetName():
            out[a.GetName()] = vtk_to_numpy(a).copy()
    return out


def read_walls_frame(path):
    """A walls_NNNNNN.vtp frame: ``polygons`` (list of (k,3) vertex arrays), ``wall_index``
    (one per polygon, or None), ``time``."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    if not os.path.isfile(path):
        raise PostError(f"{path}: no such file (listed in walls.pvd)")
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    p = r.GetOutput()
    if p is None:
        raise PostError(f"{path}: not readable as VTK XML PolyData")
    polys = []
    if p.GetPoints() is not None and p.GetNumberOfPolys() > 0:
        pts = vtk_to_numpy(p.GetPoints().GetData()).astype(float).reshape(-1, 3)
        conn = vtk_to_numpy(p.GetPolys().GetData())   # legacy layout: n, i0, .., in-1, n, ...
        k = 0
        while k < len(conn):
            n = int(conn[k])
            polys.append(pts[conn[k + 1:k + 1 + n]])
            k += n + 1
    wi = p.GetCellData().GetArray("wall_index") if p.GetCellData() is not None else None
    wall_index = vtk_to_numpy(wi).astype(int) if wi is not None else None
    if wall_index is not None and len(wall_index) != len(polys):
        wall_index = None   # cells other than polygons: the index cannot be matched
    return {"polygons": polys, "wall_index": wall_index, "time": _field_time(p)}


def wall_names(outdir):
    """Wall names in wall_index order from run.json's scenario, or [] when unavailable."""
    run = read_run_json(outdir) if os.path.isdir(outdir) else None
    walls = ((run or {}).get("scenario") or {}).get("walls") or []
    return [w.get("name", f"wall{i}") for i, w in enumerate(walls)]
