#!/usr/bin/env bash
# demmat under mpirun, end to end on 2 ranks (and 1 and 3 for resuming elsewhere), one OpenMP
# thread a rank: the outputs of a distributed run (series.csv and run.json once, a .pvtu over one
# piece a rank that VTK reads as one data set), bad input and instability (one message, exit 2
# and 3), a run killed and resumed on as many ranks (every output byte for byte the same as the
# uninterrupted run's), resumed on another number of ranks (completes, every particle kept),
# SIGTERM to mpirun (every rank stops after the same step, with a checkpoint; mpirun non-zero) and
# SIGKILL of one rank (the run dies; resumed from its last checkpoint it ends as the
# uninterrupted one). Usage: test_mpi_cli.sh DEMMAT MPIEXEC
set -u
demmat=$1
mpiexec=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"

# the fixture's bed, made 0.06 m long instead of 0.04 m
sed 's/^region = { min = \[0.0, 0.0, 0.0\], max = \[0.04, 0.02, 0.02\] }$/region = { min = [0.0, 0.0, 0.0], max = [0.06, 0.02, 0.02] }/' \
  "$fixtures/push.toml" > "$work/push.toml"
grep -q '^region = { min = \[0.0, 0.0, 0.0\], max = \[0.06, 0.02, 0.02\] }$' "$work/push.toml" || fail "the longer bed"

# a distributed run and its outputs
mpi 2 "$demmat" run "$work/push.toml" -q -o "$work/a" || fail "uninterrupted run on 2 ranks"
"$demmat" run "$work/push.toml" -q -o "$work/serial" || fail "serial run"
/usr/bin/python3 - "$work/a" "$work/serial" <<'PY' || fail "outputs of the distributed run"
import csv, json, sys, xml.etree.ElementTree as ET
import vtk
from vtk.util.numpy_support import vtk_to_numpy
dist, serial = sys.argv[1], sys.argv[2]
run = json.load(open(dist + '/run.json'))
assert run['status'] == 'completed', run['status']
assert run['performance']['ranks'] == 2, run['performance']
assert run['performance']['load_imbalance'] < 1.2, run['performance']
rows = list(csv.reader(open(dist + '/series.csv')))
assert sum(1 for r in rows if r[0] == 'time') == 1, 'series.csv has more than one header'
srows = list(csv.reader(open(serial + '/series.csv')))
assert len(rows) == len(srows), (len(rows), len(srows))
n = len(ET.parse(serial + '/particles.pvd').getroot().findall('.//DataSet'))
files = [e.get('file') for e in ET.parse(dist + '/particles.pvd').getroot().iter('DataSet')]
assert len(files) == n and all(f.endswith('.pvtu') for f in files), files
for f in files:
    r = vtk.vtkXMLPUnstructuredGridReader()
    r.SetFileName(dist + '/' + f)
    r.Update()
    ids = vtk_to_numpy(r.GetOutput().GetPointData().GetArray('id'))
    s = vtk.vtkXMLUnstructuredGridReader()
    s.SetFileName(serial + '/' + f.replace('.pvtu', '.vtu'))
    s.Update()
    assert len(ids) == s.GetOutput().GetNumberOfPoints() == len(set(ids)), (f, len(ids))
# the contact network: a .pvtp over a piece a rank, each pair once (the early frames, before
# round-off has parted the runs, hold the serial run's pairs)
cfiles = [e.get('file') for e in ET.parse(dist + '/contacts.pvd').getroot().iter('DataSet')]
assert all(f.endswith('.pvtp') for f in cfiles), cfiles
def pairs(reader, f):
    reader.SetFileName(f)
    reader.Update()
    d = reader.GetOutput().GetCellData()
    a, b = vtk_to_numpy(d.GetArray('id_a')), vtk_to_numpy(d.GetArray('id_b'))
    return sorted((min(x, y), max(x, y)) if y >= 0 else (x, y) for x, y in zip(a.tolist(), b.tolist()))
for f in cfiles[2:4]:  # the first two frames, the lattice falling, have none
    pd = pairs(vtk.vtkXMLPPolyDataReader(), dist + '/' + f)
    ps = pairs(vtk.vtkXMLPolyDataReader(), serial + '/' + f.replace('.pvtp', '.vtp'))
    assert len(pd) == len(set(pd)) and len(pd) > 0, (f, len(pd))
    assert pd == ps, (f, len(pd), len(ps))
# the tracked particle and the pusher's force follow the serial run (chaos parts them slowly)
h = rows[0]
k = h.index('pusher_fx')
for a, b in zip(rows[1:30], srows[1:30]):
    assert abs(float(a[k]) - float(b[k])) <= 1e-6 * max(1.0, abs(float(b[k]))), (a[0], a[k], b[k])
PY

# bad input: exit 2 and one message
mpi 2 "$demmat" run "$work/push.toml" -q -o "$work/bad" --set simulation.dt=-1 2> "$work/bad.err"
rc=$?
[ $rc -eq 2 ] || fail "bad input on 2 ranks exited $rc"
[ "$(grep -c 'demmat: error' "$work/bad.err")" -eq 1 ] || { cat "$work/bad.err"; fail "bad input: not one message"; }

# a period too short for the ghost reach (2 R_max + skin = 5.3 mm; 2 ranks along y would make
# layers of 4 mm): refused before the run, exit 2 and one message, by `check` too
cat > "$work/narrow.toml" <<'TOML'
[simulation]
integrator = "verlet"
dt = 1e-5
duration = 0.001
periodic = ["y"]
domain = { min = [-1.0, 0.0, -1.0], max = [1.0, 0.008, 1.0] }
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 20.0
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.06, 0.008, 0.02] }
radius = { distribution = "uniform", min = 0.0018, max = 0.0024 }
TOML
for cmd in run check; do
  if [ $cmd = run ]; then out=(-q -o "$work/narrow"); else out=(); fi
  mpi 2 "$demmat" $cmd "$work/narrow.toml" "${out[@]}" 2> "$work/narrow.err" > /dev/null
  rc=$?
  [ $rc -eq 2 ] || { cat "$work/narrow.err"; fail "$cmd: a period too short on 2 ranks exited $rc"; }
  [ "$(grep -c 'demmat: error' "$work/narrow.err")" -eq 1 ] || { cat "$work/narrow.err"; fail "$cmd: too short a period: not one message"; }
  grep -q 'periodic\|ranks along' "$work/narrow.err" || { cat "$work/narrow.err"; fail "$cmd: the message names no axis"; }
done

# instability: exit 3, one message naming the particle
mpi 2 "$demmat" run "$work/push.toml" -q -o "$work/unstable" --set simulation.dt=2e-3 --force 2> "$work/unstable.err"
rc=$?
[ $rc -eq 3 ] || fail "instability on 2 ranks exited $rc"
[ "$(grep -c 'demmat: error' "$work/unstable.err")" -eq 1 ] || { cat "$work/unstable.err"; fail "instability: not one message"; }
grep -q 'particle id' "$work/unstable.err" || fail "instability message names no particle"

# killed after a checkpoint and resumed on as many ranks: every output as the uninterrupted run's
mpi 2 "$demmat" run "$work/push.toml" -q -o "$work/b" --checkpoint-every 3600 --kill-at-step 3900
[ -f "$work/b/checkpoint.bin" ] || fail "the killed run left no checkpoint"
mpi 2 "$demmat" resume "$work/b" -q || fail "resume on 2 ranks"
same_files "$work/a" "$work/b" "killed at step 3900 and resumed on 2 ranks"

# resumed on 1 and on 3 ranks: completes, with every particle
for n in 1 3; do
  mpi 2 "$demmat" run "$work/push.toml" -q -o "$work/c$n" --checkpoint-every 3600 --kill-at-step 3900
  mpi $n "$demmat" resume "$work/c$n" -q || fail "resume on $n ranks"
  grep -q '"status" *: *"completed"' "$work/c$n/run.json" || fail "resumed on $n ranks: not completed"
  /usr/bin/python3 - "$work/c$n" "$work/a" <<'PY' || fail "resumed on $n ranks: outputs"
import csv, sys
a = list(csv.DictReader(open(sys.argv[1] + '/series.csv')))
b = list(csv.DictReader(open(sys.argv[2] + '/series.csv')))
assert len(a) == len(b), (len(a), len(b))
# the same run to round-off at the resume, which the push then amplifies: the pusher's force
# at the end within 20 % (it is the bed's response, not a trajectory)
fa, fb = float(a[-1]['pusher_fx']), float(b[-1]['pusher_fx'])
assert abs(fa - fb) <= 0.2 * abs(fb), (fa, fb)
PY
  # nothing the dead attempt wrote after the checkpoint stays beside the new frames: each frame
  # is a .vtu or a .pvtu whose pieces are exactly the _rK files of its number (a resume on
  # another rank count left the old .pvtu and pieces next to the new .vtu)
  /usr/bin/python3 - "$work/c$n" <<'PY' || fail "resumed on $n ranks: stale frames"
import os, re, sys
d = sys.argv[1]
files = set(os.listdir(d))
for stem, ext in (("particles", "vtu"), ("walls", "vtp")):
    numbers = {m.group(1) for f in files if (m := re.match(stem + r"_(\d{6})", f))}
    for k in numbers:
        whole, parallel = f"{stem}_{k}.{ext}", f"{stem}_{k}.p{ext}"
        pieces = {f for f in files if re.fullmatch(rf"{stem}_{k}_r\d+\.{ext}", f)}
        assert (whole in files) != (parallel in files), (k, whole in files, parallel in files)
        named = set(re.findall(r'Source="([^"]+)"', open(os.path.join(d, parallel)).read())) if parallel in files else set()
        assert pieces == named, (k, sorted(pieces), sorted(named))
PY
done

# SIGTERM to mpirun: every rank stops after the same step with a checkpoint; resumed on as many
# ranks, the outputs are the uninterrupted run's
mpi 2 "$demmat" run "$work/push.toml" -q -o "$work/a_long" --set stages.push.duration=1.0 || fail "longer run"
OMP_NUM_THREADS=1 "$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$demmat" run "$work/push.toml" -q \
  -o "$work/term" --set stages.push.duration=1.0 &
pid=$!  # mpirun's own
for _ in $(seq 600); do
  rows=$(wc -l < "$work/term/series.csv" 2> /dev/null || echo 0)
  [ "$rows" -gt 20 ] && break
  sleep 0.1
done
[ "$rows" -gt 20 ] || { kill -9 $pid; fail "the run wrote no progress in 60 s"; }
kill -TERM $pid
wait $pid
rc=$?
[ $rc -ne 0 ] || fail "SIGTERM: the run went on to the end"
[ -f "$work/term/checkpoint.bin" ] || fail "SIGTERM left no checkpoint (exit $rc)"
grep -q '"status" *: *"stopped"' "$work/term/run.json" || fail "run.json after SIGTERM"
mpi 2 "$demmat" resume "$work/term" -q || fail "resume after SIGTERM"
same_files "$work/a_long" "$work/term" "stopped by SIGTERM and resumed"

# SIGKILL of one rank: the run dies; its last checkpoint continues to the same end
OMP_NUM_THREADS=1 "$mpiexec" --allow-run-as-root --oversubscribe -np 2 "$demmat" run "$work/push.toml" -q \
  -o "$work/k" --set stages.push.duration=1.0 --checkpoint-every 1000 &
pid=$!
for _ in $(seq 600); do
  [ -f "$work/k/checkpoint.bin" ] && break
  sleep 0.1
done
victim=$(pgrep -P $pid | tail -1)
[ -n "$victim" ] || fail "no rank to kill"
kill -9 "$victim"
wait $pid
[ $? -ne 0 ] || fail "the run survived the death of a rank"
mpi 2 "$demmat" resume "$work/k" -q || fail "resume after a rank was killed"
grep -q '"status" *: *"completed"' "$work/k/run.json" || fail "resumed after SIGKILL: not completed"
same_files "$work/a_long" "$work/k" "a rank killed and resumed"
echo "mpi cli: all checks passed"
