#!/usr/bin/env python3
"""Reads demmat's ParaView output back with VTK and checks it against expected.json.

Run by tests/unit/test_vtk_output.cpp as `python3 check_vtk_output.py DIR`; DIR holds the .vtu/.vtp/.pvd
files and expected.json, the values the C++ test put into them. VTK's own readers are used, not a
parser of ours, so a pass means ParaView reads the same values. Exit 0 when everything matches,
1 on a mismatch, 2 when VTK is missing (the test must then fail: an unverified writer is not a
passing one).
"""
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

try:
    import numpy as np
    import vtk
    from vtk.util import numpy_support
except ImportError as exc:
    print(f"check_vtk_output: cannot import VTK for Python ({exc}); install Debian's python3-vtk9", file=sys.stderr)
    sys.exit(2)

failures = []


def fail(message):
    failures.append(message)


# VTK reports read errors through its output window, not through exceptions: capture them.
messages = vtk.vtkStringOutputWindow()
vtk.vtkOutputWindow.SetInstance(messages)


def check_raw_layout(path):
    """The encoding promised by the writer, and appended blocks that tile the data section exactly
    (VTK reads each array from its offset alone, so overlapping or gapped blocks could slip by)."""
    with open(path, "rb") as f:
        data = f.read()
    start = data.find(b'<AppendedData encoding="raw">')
    if start < 0:
        fail(f"{path}: no <AppendedData encoding=\"raw\">")
        return
    header = data[:start].decode("ascii")
    expected_order = "LittleEndian" if sys.byteorder == "little" else "BigEndian"
    if f'byte_order="{expected_order}"' not in header:
        fail(f"{path}: byte_order is not {expected_order}")
    if 'header_type="UInt64"' not in header:
        fail(f"{path}: header_type is not UInt64")
    arrays = re.findall(r"<DataArray [^>]*>", header)
    offsets = []
    for tag in arrays:
        if 'format="appended"' not in tag:
            fail(f"{path}: array not appended: {tag}")
        m = re.search(r'offset="(\d+)"', tag)
        if m:
            offsets.append(int(m.group(1)))
    underscore = data.find(b"_", start)
    section_end = data.rfind(b"\n  </AppendedData>\n</VTKFile>")
    if underscore < 0 or section_end < underscore:
        fail(f"{path}: appended data section not closed (truncated file?)")
        return
    body = data[underscore + 1:section_end]
    pos = 0
    for off in offsets:
        if off != pos:
            fail(f"{path}: array at offset {off}, previous block ends at {pos}")
            return
        size = int.from_bytes(body[pos:pos + 8], sys.byteorder)
        pos += 8 + size
    if pos != len(body):
        fail(f"{path}: appended blocks end at {pos}, data section is {len(body)} bytes")


def read(reader_class, path):
    if not os.path.isfile(path):
        fail(f"{path}: missing")
        return None
    check_raw_layout(path)
    before = len(messages.GetOutput() or "")
    reader = reader_class()
    if not reader.CanReadFile(path):
        fail(f"{path}: {reader_class.__name__} cannot read it")
        return None
    reader.SetFileName(path)
    reader.Update()
    new = (messages.GetOutput() or "")[before:]
    if new.strip():
        fail(f"{path}: VTK reported: {new.strip()}")
    return reader.GetOutput()


def array(what, data, name, dtype, components):
    a = data.GetArray(name)
    if a is None:
        fail(f"{what}: no array '{name}'")
        return None
    if a.GetNumberOfComponents() != components:
        fail(f"{what}: '{name}' has {a.GetNumberOfComponents()} components, expected {components}")
    values = numpy_support.vtk_to_numpy(a)
    if values.dtype != dtype:
        fail(f"{what}: '{name}' is {values.dtype}, expected {np.dtype(dtype)}")
    return values.reshape(-1, components) if components > 1 else values.reshape(-1)


def expect_equal(what, actual, expected, dtype):
    expected = np.asarray(expected, dtype=dtype)
    if actual is None:
        return
    if expected.size == 0:
        expected = expected.reshape(actual.shape if actual.size == 0 else (0,))
    if actual.shape != expected.shape or not np.array_equal(actual, expected):
        fail(f"{what}: got {actual.tolist()}, expected {expected.tolist()}")


def check_time(what, data, time):
    t = array(what + " field data", data.GetFieldData(), "TIME", np.float64, 1)
    expect_equal(what + " TIME", t, [time], np.float64)


def points(data):
    if data.GetPoints() is None:
        return np.zeros((0, 3))
    p = numpy_support.vtk_to_numpy(data.GetPoints().GetData())
    if p.dtype != np.float64:
        fail(f"points are {p.dtype}, expected float64")
    return p.reshape(-1, 3)


def cell_array(cells):
    return (numpy_support.vtk_to_numpy(cells.GetConnectivityArray()).astype(np.int64),
            numpy_support.vtk_to_numpy(cells.GetOffsetsArray()).astype(np.int64))


def check_particles(path, e):
    grid = read(vtk.vtkXMLUnstructuredGridReader, path)
    if grid is None:
        return
    n = len(e["id"])
    if grid.GetNumberOfPoints() != n or grid.GetNumberOfCells() != n:
        fail(f"{path}: {grid.GetNumberOfPoints()} points, {grid.GetNumberOfCells()} cells, expected {n} of each")
    check_time(path, grid, e["time"])
    expect_equal(f"{path} positions", points(grid), np.reshape(e["position"], (-1, 3)), np.float64)
    pd = grid.GetPointData()
    for name, key, dtype, comps in [("id", "id", np.int64, 1), ("radius", "radius", np.float64, 1),
                                    ("velocity", "velocity", np.float64, 3),
                                    ("angular_velocity", "angular_velocity", np.float64, 3),
                                    ("material", "material", np.int32, 1), ("force_sum", "force_sum", np.float64, 1),
                                    ("contacts", "contacts", np.int32, 1), ("force", "force", np.float64, 3)]:
        expected = np.reshape(e[key], (-1, 3)) if comps == 3 else e[key]
        expect_equal(f"{path} '{name}'", array(path, pd, name, dtype, comps), expected, dtype)
    if n:
        conn, offs = cell_array(grid.GetCells())
        expect_equal(f"{path} connectivity", conn, np.arange(n), np.int64)
        expect_equal(f"{path} offsets", offs, np.arange(n + 1), np.int64)
        types = numpy_support.vtk_to_numpy(grid.GetCellTypesArray())
        expect_equal(f"{path} cell types", types, [vtk.VTK_VERTEX] * n, types.dtype)


def check_plane_quad(what, quad, point, normal, lo, hi):
    """The square standing for an infinite plane: in the plane, centred on the projection of the
    box centre, side the box diagonal, wound counter-clockwise about the wall's normal."""
    n = np.asarray(normal)
    mid = 0.5 * (np.asarray(lo) + np.asarray(hi))
    centre = mid - np.dot(mid - point, n) * n
    side = np.linalg.norm(np.asarray(hi) - np.asarray(lo))
    tol = 1e-12 * max(1.0, side)
    if quad.shape != (4, 3):
        fail(f"{what}: {len(quad)} vertices, expected 4")
        return
    if np.max(np.abs((quad - point) @ n)) > tol:
        fail(f"{what}: vertices off the plane: {quad.tolist()}")
    if np.linalg.norm(quad.mean(axis=0) - centre) > tol:
        fail(f"{what}: centred at {quad.mean(axis=0).tolist()}, expected {centre.tolist()}")
    for k in range(4):
        edge = quad[(k + 1) % 4] - quad[k]
        following = quad[(k + 2) % 4] - quad[(k + 1) % 4]
        if abs(np.linalg.norm(edge) - side) > tol:
            fail(f"{what}: edge {k} of length {np.linalg.norm(edge)}, expected {side}")
        if abs(np.dot(edge, following)) > tol * side:
            fail(f"{what}: corner {k + 1} is not a right angle")
        turn = np.cross(edge, following)
        if np.dot(turn, n) <= 0:
            fail(f"{what}: corner {k + 1} turns against the wall normal")


def check_walls(path, e):
    poly = read(vtk.vtkXMLPolyDataReader, path)
    if poly is None:
        return
    walls = e["walls"]  # one entry per cell: a mesh wall has a cell per face, all with its index
    if poly.GetNumberOfPolys() != len(walls) or poly.GetNumberOfCells() != len(walls):
        fail(f"{path}: {poly.GetNumberOfPolys()} polygons of {poly.GetNumberOfCells()} cells, expected {len(walls)}")
    check_time(path, poly, e["time"])
    cd = poly.GetCellData()
    expect_equal(f"{path} wall_index", array(path, cd, "wall_index", np.int32, 1), [w["index"] for w in walls],
                 np.int32)
    expect_equal(f"{path} force", array(path, cd, "force", np.float64, 3),
                 np.reshape([w["force"] for w in walls], (-1, 3)), np.float64)
    expect_equal(f"{path} torque", array(path, cd, "torque", np.float64, 3),
                 np.reshape([w["torque"] for w in walls], (-1, 3)), np.float64)
    if not walls:
        return
    pts = points(poly)
    conn, offs = cell_array(poly.GetPolys())
    if len(offs) != len(walls) + 1:
        fail(f"{path}: {len(offs) - 1} polygons, expected {len(walls)}")
        return
    for k, w in enumerate(walls):
        vertices = pts[conn[offs[k]:offs[k + 1]]]
        what = f"{path} cell {k} of wall {w['index']} ({w['kind']})"
        if w["kind"] == "plane":
            check_plane_quad(what, vertices, np.asarray(w["point"]), w["normal"], e["lo"], e["hi"])
        else:
            expect_equal(what + " vertices", vertices, w["vertices"], np.float64)


def check_contacts(path, e):
    poly = read(vtk.vtkXMLPolyDataReader, path)
    if poly is None:
        return
    n = len(e["id_a"])
    if poly.GetNumberOfLines() != n or poly.GetNumberOfCells() != n:
        fail(f"{path}: {poly.GetNumberOfLines()} lines of {poly.GetNumberOfCells()} cells, expected {n}")
    check_time(path, poly, e["time"])
    cd = poly.GetCellData()
    fn = np.reshape(e["normal_force"], (-1, 3))
    expect_equal(f"{path} normal_force", array(path, cd, "normal_force", np.float64, 3), fn, np.float64)
    expect_equal(f"{path} tangential_force", array(path, cd, "tangential_force", np.float64, 3),
                 np.reshape(e["tangential_force"], (-1, 3)), np.float64)
    expect_equal(f"{path} id_a", array(path, cd, "id_a", np.int64, 1), e["id_a"], np.int64)
    expect_equal(f"{path} id_b", array(path, cd, "id_b", np.int64, 1), e["id_b"], np.int64)
    magnitude = array(path, cd, "normal_force_magnitude", np.float64, 1)
    if magnitude is not None and (magnitude.shape != (n,) or
                                  not np.allclose(magnitude, np.linalg.norm(fn, axis=1), rtol=1e-14, atol=0)):
        fail(f"{path} normal_force_magnitude: got {magnitude.tolist()}")
    if n:
        pts = points(poly)
        conn, offs = cell_array(poly.GetLines())
        expect_equal(f"{path} offsets", offs, np.arange(0, 2 * n + 1, 2), np.int64)
        ends = pts[conn].reshape(n, 2, 3)
        expect_equal(f"{path} line starts", ends[:, 0], np.reshape(e["a"], (-1, 3)), np.float64)
        expect_equal(f"{path} line ends", ends[:, 1], np.reshape(e["b"], (-1, 3)), np.float64)


def check_empty(directory, e):
    grid = read(vtk.vtkXMLUnstructuredGridReader, os.path.join(directory, e["particles"]))
    if grid is not None:
        if grid.GetNumberOfPoints() != 0 or grid.GetNumberOfCells() != 0:
            fail(f"{e['particles']}: not empty")
        check_time(e["particles"], grid, 0.0)
        for name in ["id", "radius", "velocity", "force_sum", "contacts"]:
            if grid.GetPointData().GetArray(name) is None:
                fail(f"{e['particles']}: no array '{name}'")
    for key, count in [("walls", "GetNumberOfPolys"), ("contacts", "GetNumberOfLines")]:
        poly = read(vtk.vtkXMLPolyDataReader, os.path.join(directory, e[key]))
        if poly is not None:
            if poly.GetNumberOfPoints() != 0 or getattr(poly, count)() != 0:
                fail(f"{e[key]}: not empty")
            check_time(e[key], poly, 0.0)


def check_series(directory, s):
    path = os.path.join(directory, s["file"])
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        fail(f"{path}: {exc}")
        return
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        fail(f"{path}: root is <{root.tag} type={root.get('type')}>, expected <VTKFile type=Collection>")
    entries = [(float(d.get("timestep")), d.get("file")) for d in root.findall("./Collection/DataSet")]
    expected = [(float(t), f) for t, f in s["entries"]]
    if entries != expected:
        fail(f"{path}: lists {entries}, expected {expected}")
    for t, f in entries:
        grid = read(vtk.vtkXMLUnstructuredGridReader, os.path.join(os.path.dirname(path), f))
        if grid is not None:
            check_time(f, grid, t)
            if grid.GetNumberOfPoints() != s["points"]:
                fail(f"{f}: {grid.GetNumberOfPoints()} points, expected {s['points']}")


def main():
    if len(sys.argv) != 2:
        print("usage: check_vtk_output.py DIR", file=sys.stderr)
        return 2
    directory = sys.argv[1]
    with open(os.path.join(directory, "expected.json")) as f:
        expected = json.load(f)
    check_particles(os.path.join(directory, expected["particles"]["file"]), expected["particles"])
    check_walls(os.path.join(directory, expected["walls"]["file"]), expected["walls"])
    check_contacts(os.path.join(directory, expected["contacts"]["file"]), expected["contacts"])
    check_empty(directory, expected["empty"])
    for s in expected["series"]:
        check_series(directory, s)
    for message in failures:
        print("check_vtk_output: " + message, file=sys.stderr)
    if failures:
        print(f"check_vtk_output: {len(failures)} mismatch(es) in {directory}", file=sys.stderr)
        return 1
    print(f"check_vtk_output: all VTK output in {directory} matches")
    return 0


if __name__ == "__main__":
    sys.exit(main())
