#!/usr/bin/env bash
# Exact restart: for each integrator, a run killed (as by SIGKILL) after a checkpoint and then
# resumed must produce outputs bitwise identical to an uninterrupted run: series.csv with no
# duplicated or missing rows, every VTU/VTP frame and .pvd file. At the checkpoint a wall is
# moving and contacts slide. Each integrator's run is also resumed with --scalar-kernel (the
# scalar pair loop), to the same bits. The same with the checkpoint on the last step of each
# kind of stage. Also: SIGINT stops gracefully with a checkpoint and exit 130, and a corrupt
# checkpoint is refused. Usage: test_restart.sh DEMMAT
set -u
demmat=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"

cp "$fixtures/push.toml" "$work/push.toml"

for integrator in gear5 verlet taylor; do
  set_args=(--set simulation.integrator=$integrator)
  "$demmat" run "$work/push.toml" "${set_args[@]}" -q -o "$work/a_$integrator" || fail "$integrator: uninterrupted run"
  # killed at step 3900 (in the push stage), 300 steps after the checkpoint of step 3600
  "$demmat" run "$work/push.toml" "${set_args[@]}" -q -o "$work/b_$integrator" --checkpoint-every 3600 --kill-at-step 3900
  rc=$?
  [ $rc -eq 137 ] || fail "$integrator: the killed run exited $rc"
  [ -f "$work/b_$integrator/checkpoint.bin" ] || fail "$integrator: no checkpoint"
  cp -r "$work/b_$integrator" "$work/c_$integrator"
  "$demmat" resume "$work/b_$integrator" -q || fail "$integrator: resume"
  grep -q '"status" *: *"completed"' "$work/b_$integrator/run.json" || fail "$integrator: resumed run not completed"
  same_files "$work/a_$integrator" "$work/b_$integrator" "$integrator"
  # resumed with the scalar pair loop instead of the vectorised kernel: the same bits
  "$demmat" resume "$work/c_$integrator" -q --scalar-kernel || fail "$integrator: resume --scalar-kernel"
  grep -q '"status" *: *"completed"' "$work/c_$integrator/run.json" || fail "$integrator: run resumed with --scalar-kernel not completed"
  grep -q '"pair_kernel" *: *"scalar"' "$work/c_$integrator/run.json" || fail "$integrator: --scalar-kernel not in run.json"
  same_files "$work/a_$integrator" "$work/c_$integrator" "$integrator, resumed with --scalar-kernel"
  sliding=$(awk -F, 'NR > 1 && $1 > 0.0359 && $1 < 0.0361 { print $8 }' "$work/a_$integrator/series.csv")
  [ "${sliding:-0}" -gt 0 ] || fail "$integrator: no sliding contact near the checkpoint (got '$sliding')"
done

# The laws beyond the paper, whose history records are wider (EPSD rolling spring, JKR state),
# with the energy budget's columns: killed and resumed, every output byte for byte the same
# (the threaded force pass with them: test_rolling_cohesion.cpp, below kParallelMinimum here).
every_law "$demmat" && for law in "epsd jkr" "constant dmt"; do
  read -r rolling cohesion <<< "$law"
  set_args=(--set contact.rolling=$rolling --set contact.cohesion=$cohesion --set materials.grain.mu_r=0.1
            --set materials.grain.rolling_damping=0.3 --set materials.grain.surface_energy=0.05
            --set output.energy_budget=true)
  tag="${rolling}_${cohesion}"
  "$demmat" run "$work/push.toml" "${set_args[@]}" -q -o "$work/a_$tag" || fail "$tag: uninterrupted run"
  "$demmat" run "$work/push.toml" "${set_args[@]}" -q -o "$work/b_$tag" --checkpoint-every 3600 \
    --kill-at-step 3900
  [ $? -eq 137 ] || fail "$tag: the killed run did not die at step 3900"
  "$demmat" resume "$work/b_$tag" -q || fail "$tag: resume"
  same_files "$work/a_$tag" "$work/b_$tag" "$tag"
  head -1 "$work/a_$tag/series.csv" | grep -q ',energy_balance$' || fail "$tag: no energy budget columns"
done

# A checkpoint on the very last step of a stage: the resumed run must end that stage on the same
# step (it once ran a stage ended by its kinetic energy on for another 50 steps or more). One
# stage of each kind: ended by its kinetic energy after min_duration under a stiffness cap, a
# stiffness ramp ended by its duration, then a stage that places a blade on the bed and drives
# it down.
cat > "$work/stages.toml" <<'TOML'
[simulation]
integrator = "gear5"
dt = 1e-5
impact_speed = 0.5
gravity = [0.0, 0.0, -9.81]
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 50.0
gamma_t = 10.0
mu = 0.3
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.03, 0.015, 0.015] }
radius = { distribution = "uniform", min = 0.0018, max = 0.0024 }
velocity_jitter = 0.02
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[walls]]
name = "plate"
type = "rectangle"
center = [0.015, 0.0075, 0.06]
u = [0.0, 0.0, 0.02]
v = [0.0, 0.006, 0.0]
material = "grain"
[[walls]]
name = "left"
type = "plane"
point = [0.0, 0, 0]
normal = [1.0, 0, 0]
material = "grain"
[[walls]]
name = "right"
type = "plane"
point = [0.03, 0, 0]
normal = [-1.0, 0, 0]
material = "grain"
[[walls]]
name = "front"
type = "plane"
point = [0.0, 0, 0]
normal = [0.0, 1, 0]
material = "grain"
[[walls]]
name = "back"
type = "plane"
point = [0.0, 0.015, 0]
normal = [0.0, -1, 0]
material = "grain"
[[stages]]
name = "settle"
duration = 0.5
stop_kinetic_energy_below = 1e-7
min_duration = 0.01
drag = 150.0
stiffness_cap = 1e6
[[stages]]
name = "stiffen"
duration = 0.003
drag = 20.0
stiffness_ramp = true
[[stages]]
name = "press"
duration = 0.004
place_on_bed = { walls = ["plate"], gap = 0.0005 }
walls = { plate = { velocity = [0.0, 0.0, -0.5] } }
[output]
vtk_interval = 0.002
series_interval = 0.0002
contacts = true
track = [3]
TOML
same_outputs() {  # DIR_A DIR_B WHAT
  same_files "$1" "$2" "$3"
  /usr/bin/python3 -c "
import json, sys
a, b = (json.load(open(d + '/run.json'))['stages'] for d in sys.argv[1:3])
key = lambda s: [(r['name'], r['start_s'], r['end_s'], r['steps'], r['ended_by']) for r in s]
assert key(a) == key(b), (key(a), key(b))
" "$1" "$2" || fail "$3: run.json stages differ after restart"
}
for integrator in gear5 verlet taylor; do
  # with a frame at each stage's end, which the resumed run must write again as the first did
  set_args=(--set simulation.integrator=$integrator --set output.frame_at_stage_end=true)
  "$demmat" run "$work/stages.toml" "${set_args[@]}" -q -o "$work/s_$integrator" || fail "$integrator: stages run"
  ends=$(/usr/bin/python3 -c "
import json, sys
stages = json.load(open(sys.argv[1] + '/run.json'))['stages']
assert [s['name'] for s in stages] == ['settle', 'stiffen', 'press'], stages
assert stages[0]['ended_by'].startswith('kinetic energy'), stages[0]
assert stages[1]['ended_by'] == 'duration', stages[1]
total = 0
for s in stages[:-1]:
    total += s['steps']
    print(total)
" "$work/s_$integrator") || fail "$integrator: the stages did not end as planned"
  for end in $ends; do
    out="$work/s_${integrator}_$end"
    "$demmat" run "$work/stages.toml" "${set_args[@]}" -q -o "$out" --checkpoint-every "$end" --kill-at-step $((end + 1))
    [ $? -eq 137 ] || fail "$integrator: the run killed after step $end did not exit 137"
    "$demmat" resume "$out" -q || fail "$integrator: resume from the last step of a stage ($end)"
    same_outputs "$work/s_$integrator" "$out" "$integrator, checkpoint at the end of a stage (step $end)"
  done
done

# SIGINT: finish the step, checkpoint, complete outputs, exit 130; resume completes. The signal
# is sent once the run has written 20 series rows (not after a fixed sleep, which a loaded
# machine can outrun).
"$demmat" run "$work/push.toml" --set stages.push.duration=2.0 -q -o "$work/int" &
pid=$!
for _ in $(seq 600); do
  rows=$(wc -l < "$work/int/series.csv" 2> /dev/null || echo 0)
  [ "$rows" -gt 20 ] && break
  sleep 0.1
done
[ "$rows" -gt 20 ] || { kill -9 $pid; fail "the run wrote no progress in 60 s"; }
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] || fail "SIGINT exit $rc"
[ -f "$work/int/checkpoint.bin" ] || fail "SIGINT left no checkpoint"
grep -q '"status" *: *"stopped"' "$work/int/run.json" || fail "run.json after SIGINT"
/usr/bin/python3 -c "
import csv, sys, xml.etree.ElementTree as ET
rows = list(csv.DictReader(open(sys.argv[1] + '/series.csv')))
t = [float(r['time']) for r in rows]
assert all(b > a for a, b in zip(t, t[1:])), 'series rows out of order'
for e in ET.parse(sys.argv[1] + '/particles.pvd').getroot().iter('DataSet'):
    open(sys.argv[1] + '/' + e.get('file')).close()
" "$work/int" || fail "outputs after SIGINT"

# a corrupt checkpoint is refused with a clear message
cp -r "$work/int" "$work/bad"
printf 'XXXX' | dd of="$work/bad/checkpoint.bin" bs=1 seek=100 conv=notrunc 2> /dev/null
"$demmat" resume "$work/bad" -q 2> "$work/err.txt"
rc=$?
[ $rc -ne 0 ] || fail "a corrupt checkpoint was accepted"
grep -q "checksum mismatch" "$work/err.txt" || { cat "$work/err.txt"; fail "corrupt checkpoint message"; }

# A turning wall: a cross-shaped blade (a body of two rectangles, one mesh wall) lowered into the
# bed along a table of velocities while it swings about its vertical axis along a sine; killed
# in that stage, with the blade turned and contacts on it, and resumed: its motion state (the
# tables, the sine, the rotation reached, the pivot carried down) must survive bitwise, and the
# series gains the blade's torque about its axis (blade_taxis).
cat > "$work/stir.toml" <<'TOML'
[simulation]
integrator = "gear5"
dt = 1e-5
impact_speed = 0.5
gravity = [0.0, 0.0, -9.81]
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 50.0
gamma_t = 10.0
mu = 0.3
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.03, 0.015, 0.015] }
radius = { distribution = "uniform", min = 0.0018, max = 0.0024 }
velocity_jitter = 0.02
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[walls]]
name = "left"
type = "plane"
point = [0.0, 0, 0]
normal = [1.0, 0, 0]
material = "grain"
[[walls]]
name = "right"
type = "plane"
point = [0.03, 0, 0]
normal = [-1.0, 0, 0]
material = "grain"
[[walls]]
name = "front"
type = "plane"
point = [0, 0.0, 0]
normal = [0, 1.0, 0]
material = "grain"
[[walls]]
name = "back"
type = "plane"
point = [0, 0.015, 0]
normal = [0, -1.0, 0]
material = "grain"
[[walls]]
name = "blade_x"
body = "blade"
type = "rectangle"
center = [0.015, 0.0075, 0.03]
u = [0.008, 0.0, 0.0]
v = [0.0, 0.0, 0.005]
material = "grain"
motion = { axis_point = [0.015, 0.0075, 0.03] }
[[walls]]
name = "blade_y"
body = "blade"
type = "rectangle"
center = [0.015, 0.0075, 0.03]
u = [0.0, 0.006, 0.0]
v = [0.0, 0.0, 0.005]
material = "grain"
motion = { axis_point = [0.015, 0.0075, 0.03] }
[[stages]]
name = "settle"
duration = 0.01
[[stages]]
name = "stir"
duration = 0.03
walls.blade = { velocity_table = { time = [0.0, 0.03], velocity = [[0.0, 0.0, -1.0], [0.0, 0.0, 0.0]] }, angular_sine = { amplitude = [0.0, 0.0, 0.5], frequency = 25.0 } }
[output]
vtk_interval = 0.004
series_interval = 0.0004
contacts = true
TOML
"$demmat" run "$work/stir.toml" -q -o "$work/a_stir" || fail "stir: uninterrupted run"
# killed at step 3700 (in the stir stage, the blade in the bed), 300 steps after the checkpoint
"$demmat" run "$work/stir.toml" -q -o "$work/b_stir" --checkpoint-every 3400 --kill-at-step 3700
rc=$?
[ $rc -eq 137 ] || fail "stir: the killed run exited $rc"
"$demmat" resume "$work/b_stir" -q || fail "stir: resume"
same_files "$work/a_stir" "$work/b_stir" "stir"
/usr/bin/python3 -c "
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + '/series.csv')))
near = [r for r in rows if 0.0335 < float(r['time']) < 0.0345]
assert near and max(abs(float(r['blade_taxis'])) for r in near) > 0, 'no torque on the blade near the checkpoint'
" "$work/a_stir" || fail "stir: blade_taxis"
# Insertion: a box poured into at a count rate, then at a mass rate while it drains through an
# opening in its floor (a domain below removes what falls out); killed mid-pour in each stage,
# after a checkpoint, and resumed: the inserters' random state and counts come back, so the
# outputs are the same bits, series.csv's inserted and removed columns included.
cat > "$work/pour.toml" <<'TOML'
[simulation]
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
domain = { min = [-0.01, -0.01, -0.005], max = [0.05, 0.05, 0.1], on_leaving = "remove" }
[materials.grain]
E = 5e6
gamma_n = 1000.0
gamma_t = 100.0
mu = 0.3
density = 2500.0
[[walls]]
name = "floor"
type = "rectangle"
center = [0.01, 0.02, 0.0]
u = [0.01, 0.0, 0.0]
v = [0.0, 0.02, 0.0]
material = "grain"
[[walls]]
name = "left"
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]
material = "grain"
[[walls]]
name = "right"
type = "plane"
point = [0.04, 0, 0]
normal = [-1, 0, 0]
material = "grain"
[[walls]]
name = "front"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]
material = "grain"
[[walls]]
name = "back"
type = "plane"
point = [0, 0.04, 0]
normal = [0, -1, 0]
material = "grain"
[[stages]]
name = "fill"
duration = 0.03
[[stages.insert]]
material = "grain"
region = { min = [0.0, 0.0, 0.01], max = [0.04, 0.04, 0.04] }
radius = { distribution = "normal", mean = 0.002, std = 0.0003, min = 0.0015, max = 0.0025 }
count_per_second = 4000
velocity = [0.0, 0.0, -0.3]
velocity_jitter = 0.05
[[stages]]
name = "drain"
duration = 0.03
[[stages.insert]]
material = "grain"
region = { min = [0.0, 0.0, 0.01], max = [0.04, 0.04, 0.04] }
radius = { distribution = "uniform", min = 0.0015, max = 0.0025 }
mass_per_second = 0.5
seed = 11
[output]
vtk_interval = 0.01
series_interval = 0.0005
TOML
"$demmat" run "$work/pour.toml" -q -o "$work/a_pour" || fail "pour: uninterrupted run"
for kill in 2500 4700; do
  # killed 300 steps after a checkpoint: in the fill stage (count rate), then in the drain stage
  "$demmat" run "$work/pour.toml" -q -o "$work/b_pour_$kill" --checkpoint-every $((kill - 300)) --kill-at-step $kill
  rc=$?
  [ $rc -eq 137 ] || fail "pour: the run killed at step $kill exited $rc"
  "$demmat" resume "$work/b_pour_$kill" -q || fail "pour: resume after the kill at step $kill"
  same_files "$work/a_pour" "$work/b_pour_$kill" "pour, killed at step $kill"
done
/usr/bin/python3 -c "
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + '/series.csv')))
last = rows[-1]
assert int(last['inserted']) >= 120 and int(last['removed']) > 0, (last['inserted'], last['removed'])
" "$work/a_pour" || fail "pour: nothing poured or nothing drained"
echo PASS
