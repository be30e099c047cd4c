#!/usr/bin/env bash
# End-to-end checks of the command line: exit codes, no output directory on bad input, the
# unstable-dt refusal and --force, a real run whose files are read back with VTK, and the
# instability diagnostic. Usage: test_cli.sh DEMMAT SOURCE_DIR
set -u
demmat=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"
fail() { echo "FAIL: $*"; exit 1; }

"$demmat" --version | grep -q "demmat" || fail "--version"
"$demmat" --help | grep -q "run" || fail "--help lists run"

# every example passes check
# (a build of the paper's laws only refuses the examples of other laws, naming the option)
for f in "$src"/examples/*.toml; do
  if ! "$demmat" check "$f" > "$work/check.txt" 2>&1; then
    ! every_law "$demmat" && grep -q "compiles the paper's laws only" "$work/check.txt" && continue
    cat "$work/check.txt"; fail "check $f"
  fi
done
grep -q "T_c" "$work/check.txt" || fail "check prints T_c"

cat > "$work/drop.toml" <<'TOML'
[simulation]
integrator = "verlet"
dt = 2e-5
gravity = [0.0, 0.0, -9.81]
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 20.0
mu = 0.5
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.03, 0.03, 0.03] }
radius = { distribution = "uniform", min = 0.002, max = 0.0025 }
velocity_jitter = 0.01
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, -0.001]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[stages]]
name = "fall"
duration = 0.05
[[stages]]
name = "rest"
duration = 0.02
drag = 5.0
[output]
vtk_interval = 0.01
series_interval = 0.001
contacts = true
track = [0]
TOML

# bad input: exit 2, nothing written
sed 's/gamma_n = 20.0/gamma_n = -1.0/' "$work/drop.toml" > "$work/bad.toml"
"$demmat" run "$work/bad.toml" -o "$work/bad_out" 2> "$work/err.txt"; rc=$?
[ $rc -eq 2 ] || fail "bad input exit $rc"
[ ! -e "$work/bad_out" ] || fail "bad input left an output directory"
grep -q "bad.toml:.*materials.grain.gamma_n" "$work/err.txt" || { cat "$work/err.txt"; fail "message names file and key"; }

# a dt that cannot resolve the collisions is refused, and runs with --force
"$demmat" run "$work/drop.toml" --set simulation.dt=1e-3 -o "$work/coarse" 2> "$work/err.txt"; rc=$?
[ $rc -eq 2 ] || fail "unresolved dt exit $rc"
grep -q "T_c/5" "$work/err.txt" || fail "refusal explains T_c"
[ ! -e "$work/coarse" ] || fail "refused run left an output directory"
"$demmat" run "$work/drop.toml" --set simulation.dt=1e-3 --set simulation.max_overlap=0.3 --force -q -o "$work/coarse" 2> "$work/err.txt"; rc=$?
[ $rc -eq 3 ] || { cat "$work/err.txt"; fail "a forced unstable run should stop with exit 3, got $rc"; }
grep -q "unstable at step" "$work/err.txt" || fail "instability diagnostic"
grep -q "particle id" "$work/err.txt" || fail "diagnostic names the particle"
/usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['status']=='unstable', d['status']" "$work/coarse/run.json" || fail "run.json status unstable"

# a real run, read back
"$demmat" run "$work/drop.toml" -o "$work/out" > "$work/log.txt" 2>&1 || { cat "$work/log.txt"; fail "run"; }
grep -q "particle-steps/s" "$work/log.txt" || fail "summary"
/usr/bin/python3 "$src/tests/cli/check_run_output.py" "$work/out" || fail "run output read-back"
# check: EPSD rolling resistance at a large mu_r with dt > T_c/40 is warned of, the per-pair
# values are printed, and a refused law combination names its key
if every_law "$demmat"; then
  "$demmat" check "$src/examples/box_fig6b.toml" --set contact.rolling=epsd --set materials.ball.mu_r=0.5 \
    --set simulation.dt=0.0006 > "$work/epsd.txt" 2>&1 || fail "check with epsd"
  grep -q 'warning: .*epsd.* mu_r = 0.5 needs dt <= T_c/40' "$work/epsd.txt" || { cat "$work/epsd.txt"; fail "no EPSD step warning"; }
  grep -q 'ball-ball: mu_r = 0.5, eta_r = 0' "$work/epsd.txt" || fail "check does not print the pair's mu_r"
  "$demmat" check "$src/examples/box_fig6b.toml" --set contact.rolling=epsd --set materials.ball.mu_r=0.1 \
    --set simulation.dt=0.0006 2>&1 | grep -q "T_c/40" && fail "EPSD step warning at mu_r = 0.1"
fi
"$demmat" check "$src/examples/box_fig6b.toml" --set contact.cohesion=jkr --set contact.normal=hooke > "$work/jkr.txt" 2>&1
[ $? -eq 2 ] && grep -q 'contact.cohesion: .*needs contact.normal = "hertz"' "$work/jkr.txt" || { cat "$work/jkr.txt"; fail "JKR with Hooke not refused by key"; }
# a frame at each stage's end (output.frame_at_stage_end; a stage's frame_at_end overrides it):
# frames at 0, the end of "fall" and the end of the run (vtk_interval = 0: else the first and last only)
frames() { grep -c '<DataSet' "$1/particles.pvd"; }
"$demmat" run "$work/drop.toml" -q -o "$work/ends" --set output.vtk_interval=0 --set output.frame_at_stage_end=true || fail "frame_at_stage_end"
[ "$(frames "$work/ends")" = 3 ] || fail "frame_at_stage_end: $(frames "$work/ends") frames, expected 3"
grep -q 'timestep="0.05"' "$work/ends/particles.pvd" || { cat "$work/ends/particles.pvd"; fail "no frame at the end of stage fall"; }
"$demmat" run "$work/drop.toml" -q -o "$work/ends_off" --set output.vtk_interval=0 --set output.frame_at_stage_end=true \
  --set stages.fall.frame_at_end=false || fail "frame_at_end = false"
[ "$(frames "$work/ends_off")" = 2 ] || fail "a stage's frame_at_end = false: $(frames "$work/ends_off") frames"
"$demmat" run "$work/drop.toml" -q -o "$work/ends_one" --set output.vtk_interval=0 --set stages.fall.frame_at_end=true || fail "frame_at_end"
[ "$(frames "$work/ends_one")" = 3 ] || fail "a stage's frame_at_end = true: $(frames "$work/ends_one") frames"
# mass flow: three spheres fall through a counting plane and out of the domain; the series
# counts them and their mass as crossed (net, along the plane's normal) and as removed, and a run
# killed after a checkpoint and resumed writes the same series byte for byte
cat > "$work/fall.toml" <<'TOML'
[simulation]
integrator = "verlet"
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
domain = { min = [-0.1, -0.1, -0.03], max = [0.1, 0.1, 0.1] }
duration = 0.2
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 20.0
mu = 0.5
density = 2500.0
[[particles]]
kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.05], [0.02, 0.0, 0.04], [0.04, 0.0, 0.06]]
radius = 0.002
[output]
series_interval = 0.01
counters = { outlet = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, -1.0] } }
TOML
"$demmat" run "$work/fall.toml" -q -o "$work/fall" || fail "the falling spheres"
/usr/bin/python3 - "$work/fall/series.csv" <<'PY' || fail "mass flow columns"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
m = 2500.0 * 4.0 / 3.0 * math.pi * 0.002 ** 3
last = rows[-1]
assert int(last["removed"]) == 3 and float(last["outlet_crossed"]) == 3, last
for key in ("removed_mass", "outlet_crossed_mass"):
    assert abs(float(last[key]) - 3 * m) < 1e-12, (key, last[key], 3 * m)
assert float(last["inserted_mass"]) == 0.0
# the count rises as each crosses z = 0 (after sqrt(2 z0 / g) = 0.090, 0.101 and 0.111 s of
# free fall: the rows at 0.10, 0.11 and 0.12 s), never falls
counts = [float(r["outlet_crossed"]) for r in rows]
assert counts[:13] == [0.0] * 10 + [1.0, 2.0, 3.0] and counts == sorted(counts), counts
PY
"$demmat" run "$work/fall.toml" -q -o "$work/fall_k" --checkpoint-every 10000 --kill-at-step 10500
"$demmat" resume "$work/fall_k" -q || fail "resume of the falling spheres"
cmp -s "$work/fall/series.csv" "$work/fall_k/series.csv" || fail "the counters differ after a resume"
# which pair kernel the run takes, and why not the vectorised one (Tsuji damping fell back to the
# scalar loop with no word)
"$demmat" check "$work/drop.toml" | grep -q "^pair kernel: vectorised (.*), every stage" || fail "check: no vectorised kernel line"
"$demmat" check "$work/drop.toml" --set contact.normal=hooke | grep -q "^pair kernel: scalar, every stage: the vectorised kernel covers Hertz" ||
  fail "check: no reason for the scalar loop"
/usr/bin/python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['performance']; assert p['pair_kernel_reason'].startswith('vectorised'), p" \
  "$work/fall/run.json" || fail "run.json: pair_kernel_reason"
echo "PASS"
