#!/usr/bin/env bash
# Outputs never corrupt: a run is killed with SIGKILL at random moments (fixed seed, 8 times);
# every file left behind must parse: each VTU/VTP with VTK's reader, each .pvd listing only
# files that exist and parse, run.json as JSON, series.csv with whole rows only (every row has
# the header's number of fields). Usage: test_kill.sh DEMMAT
set -u
demmat=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"
cp "$fixtures/pour.toml" "$work/pour.toml" || exit 1
RANDOM=7
for k in 1 2 3 4 5 6 7 8; do
  out="$work/out$k"
  "$demmat" run "$work/pour.toml" -q -o "$out" --checkpoint-every 700 &
  pid=$!
  sleep "0.$((RANDOM % 9 + 1))$((RANDOM % 10))"
  kill -KILL $pid 2> /dev/null
  wait $pid 2> /dev/null
  /usr/bin/python3 - "$out" <<'PY' || exit 1
import csv, glob, json, os, sys, xml.etree.ElementTree as ET
import vtk
out = sys.argv[1]
def fail(m):
    print("FAIL:", m); sys.exit(1)
if os.path.exists(f"{out}/run.json"):
    json.load(open(f"{out}/run.json"))
if os.path.exists(f"{out}/series.csv"):
    rows = list(csv.reader(open(f"{out}/series.csv")))
    if rows:
        n = len(rows[0])
        for r in rows[1:]:
            if len(r) != n: fail(f"series.csv: a row of {len(r)} fields, header has {n}")
            [float(x) for i, x in enumerate(r) if i != 2]
for path in glob.glob(f"{out}/*.vt?"):
    if ".tmp" in path: continue
    reader = vtk.vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtk.vtkXMLPolyDataReader()
    errors = vtk.vtkStringOutputWindow(); vtk.vtkOutputWindow.SetInstance(errors)
    reader.SetFileName(path); reader.Update()
    if reader.GetErrorCode() != 0 or "ERROR" in errors.GetOutput(): fail(f"{path} does not parse")
for pvd in glob.glob(f"{out}/*.pvd"):
    for e in ET.parse(pvd).getroot().iter("DataSet"):
        if not os.path.exists(f"{out}/{e.get('file')}"): fail(f"{pvd} lists a missing file")
print("ok", out, len(glob.glob(f"{out}/*.vtu")), "frames")
PY
done
echo PASS
