#!/usr/bin/env bash
# The output directory of a run, end to end: command-line errors exit 2 (not CLI11's 105+), a
# sane bound on --threads, one process at a time in OUTDIR (a second run, resume or restart is
# refused naming the holder; a SIGKILL leaves no stale lock), an unfinished run is refused
# unless --overwrite and a finished one replaced whole, a refused resume or restart changes
# nothing in OUTDIR, leftover temporary files are removed, run.json records a failure and the
# death of an earlier process, and a run directory moved with its scenario still resumes.
# Usage: test_run_dir.sh DEMMAT
set -u
demmat=$(realpath "$1")
work=$(mktemp -d)
trap 'kill -9 $(jobs -p) 2> /dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cd "$work" || exit 1

cat > drop.toml <<'TOML'
[simulation]
integrator = "verlet"
dt = 1e-5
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
region = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.02] }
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
duration = 0.04
[output]
vtk_interval = 0.01
series_interval = 0.001
TOML

# the state of a directory: every file (hidden ones too) with its checksum
snapshot() { (cd "$1" && find . -type f | sort | xargs -r sha256sum); }
expect_rc() {  # EXPECTED WHAT COMMAND...
  local want=$1 what=$2
  shift 2
  "$@" > out.txt 2> err.txt
  local rc=$?
  [ $rc -eq "$want" ] || { cat out.txt err.txt; fail "$what: exit $rc, expected $want"; }
}

# --- command-line errors are bad input: exit 2 -------------------------------------------
expect_rc 2 "missing scenario" "$demmat" run no_such.toml -o cli
expect_rc 2 "scenario that is a directory" "$demmat" run "$work" -o cli
expect_rc 2 "--threads -1" "$demmat" run drop.toml --threads -1 -o cli
expect_rc 2 "--threads abc" "$demmat" run drop.toml --threads abc -o cli
expect_rc 2 "--restart of a missing file" "$demmat" run drop.toml --restart no_such.bin -o cli
expect_rc 2 "an unknown option" "$demmat" run drop.toml --no-such-option -o cli
expect_rc 2 "resume of a missing directory" "$demmat" resume no_such_dir
expect_rc 2 "--checkpoint-every -1" "$demmat" run drop.toml --checkpoint-every -1 -o cli
expect_rc 2 "--checkpoint-minutes -1" "$demmat" run drop.toml --checkpoint-minutes -1 -o cli
expect_rc 2 "--threads 100000" "$demmat" run drop.toml --threads 100000 -o cli
grep -q "hardware threads" err.txt || { cat err.txt; fail "--threads 100000: the message does not give the bound"; }
expect_rc 2 "resume --threads 20000" "$demmat" resume "$work" --threads 20000
[ ! -e cli ] || fail "a refused command line created its output directory"
expect_rc 0 "--help" "$demmat" run --help
expect_rc 0 "--version" "$demmat" --version

# --- a finished run is replaced whole ------------------------------------------------------
expect_rc 0 "first run" "$demmat" run drop.toml -q -o fin --set output.vtk_interval=0.005
[ "$(ls fin/particles_*.vtu | wc -l)" -eq 9 ] || fail "first run: expected 9 frames"
expect_rc 0 "second run into a finished run's directory" "$demmat" run drop.toml -o fin
grep -q "replacing the earlier run in fin" out.txt || { cat out.txt; fail "the second run did not say it replaces the first"; }
expect_rc 0 "reference run" "$demmat" run drop.toml -q -o ref
[ "$(ls fin)" = "$(ls ref)" ] || { ls fin ref; fail "stale files of the first run left beside the second"; }
for f in series.csv particles.pvd particles_000004.vtu; do
  cmp -s "fin/$f" "ref/$f" || fail "replaced run: $f differs from a fresh run's"
done

# --- an unfinished run is refused, unless --overwrite -------------------------------------
expect_rc 137 "killed run" "$demmat" run drop.toml -q -o unf --checkpoint-every 500 --kill-at-step 1200
[ -f unf/checkpoint.bin ] || fail "the killed run left no checkpoint"
before=$(snapshot unf)
expect_rc 2 "run into an unfinished run" "$demmat" run drop.toml -q -o unf
grep -q "demmat resume unf" err.txt || { cat err.txt; fail "the refusal does not say how to resume"; }
grep -q -- "--overwrite" err.txt || { cat err.txt; fail "the refusal does not name --overwrite"; }
[ "$(snapshot unf)" = "$before" ] || fail "a refused run changed the unfinished run's directory"

# --- a refused resume or restart changes nothing ------------------------------------------
cp -r unf bad
printf 'XXXX' | dd of=bad/checkpoint.bin bs=1 seek=200 conv=notrunc 2> /dev/null
before=$(snapshot bad)
expect_rc 2 "resume from a corrupt checkpoint" "$demmat" resume bad -q
grep -q "checksum mismatch" err.txt || { cat err.txt; fail "corrupt checkpoint: message"; }
[ "$(snapshot bad)" = "$before" ] || { snapshot bad; fail "a refused resume (corrupt checkpoint) changed OUTDIR"; }
expect_rc 2 "run --restart from a corrupt checkpoint" "$demmat" run drop.toml -q -o bad --restart bad/checkpoint.bin
[ "$(snapshot bad)" = "$before" ] || fail "a refused restart changed OUTDIR"
rm -rf bad && cp -r unf bad
truncate -s 300 bad/checkpoint.bin
before=$(snapshot bad)
expect_rc 2 "resume from a truncated checkpoint" "$demmat" resume bad -q
grep -q "truncated" err.txt || { cat err.txt; fail "truncated checkpoint: message"; }
[ "$(snapshot bad)" = "$before" ] || fail "a refused resume (truncated checkpoint) changed OUTDIR"
rm -rf bad && mkdir edited && cp drop.toml edited/ && (cd edited && "$demmat" run drop.toml -q -o unf \
  --checkpoint-every 500 --kill-at-step 1200 > /dev/null 2>&1)
sed -i 's/mu = 0.5/mu = 0.4/' edited/drop.toml
before=$(snapshot edited/unf)
expect_rc 2 "resume after the scenario was edited" "$demmat" resume edited/unf -q
grep -q "another scenario" err.txt || { cat err.txt; fail "edited scenario: message"; }
[ "$(snapshot edited/unf)" = "$before" ] || fail "a refused resume (edited scenario) changed OUTDIR"

# --- the run directory can be moved with its scenario (resume.toml is relative) -----------
mkdir moved && cp drop.toml moved/ && mv unf moved/unf
grep -q "^scenario = '../drop.toml'" moved/unf/resume.toml || { cat moved/unf/resume.toml; fail "resume.toml path"; }
# a leftover temporary file of the killed process
echo junk > moved/unf/particles.pvd.tmp.99999
expect_rc 0 "resume of a moved run directory" "$demmat" resume moved/unf -q
[ ! -e moved/unf/particles.pvd.tmp.99999 ] || fail "resume left a temporary file of the killed process"
/usr/bin/python3 - moved/unf/run.json <<'PY' || fail "run.json does not record the killed attempt"
import json, sys
d = json.load(open(sys.argv[1]))
a = d["attempts"]
assert d["status"] == "completed", d["status"]
assert [x["status"] for x in a] == ["died", "completed"], a
assert a[0]["command"] == "run" and a[1]["command"] == "resume" and a[1]["from_step"] == 1000, a
PY
cmp -s moved/unf/series.csv ref/series.csv || fail "the resumed moved run differs from an uninterrupted one"

# --- --overwrite replaces an unfinished run completely ------------------------------------
expect_rc 137 "killed run (2)" "$demmat" run drop.toml -q -o ovw --checkpoint-every 500 --kill-at-step 1200
echo junk > ovw/walls.pvd.tmp.4242
expect_rc 0 "run --overwrite" "$demmat" run drop.toml -q -o ovw --overwrite
[ "$(ls ovw)" = "$(ls ref)" ] || { ls ovw ref; fail "--overwrite left files of the old run"; }
cmp -s ovw/series.csv ref/series.csv || fail "--overwrite: series differs from a fresh run's"

# --- one process at a time in OUTDIR; a SIGKILL leaves no stale lock -----------------------
"$demmat" run drop.toml -q -o busy --set stages.fall.duration=100 --checkpoint-every 2000 &
holder=$!
for _ in $(seq 600); do
  [ -f busy/checkpoint.bin ] && break
  sleep 0.1
done
[ -f busy/checkpoint.bin ] || fail "the long run wrote no checkpoint"
expect_rc 2 "a second run into a busy directory" "$demmat" run drop.toml -q -o busy --overwrite
grep -q "in use by pid $holder" err.txt || { cat err.txt; fail "the refusal does not name the holder (pid $holder)"; }
expect_rc 2 "resume of a busy directory" "$demmat" resume busy -q
grep -q "in use by pid $holder" err.txt || { cat err.txt; fail "resume refusal does not name the holder"; }
kill -0 $holder || fail "the holder died"
kill -9 $holder
wait $holder 2> /dev/null
"$demmat" resume busy -q &
resumer=$!
for _ in $(seq 600); do
  grep -q "pid $resumer " busy/.demmat.lock 2> /dev/null && break
  sleep 0.1
done
grep -q "pid $resumer " busy/.demmat.lock 2> /dev/null || { kill -9 $resumer; fail "resume after a SIGKILL of the holder did not take the directory (a stale lock?)"; }
kill -INT $resumer
wait $resumer
rc=$?
[ $rc -eq 130 ] || fail "resume after a SIGKILL of the holder: exit $rc"
[ ! -e busy/.demmat.lock ] || fail "the holder file outlived a run that ended normally"

# --- run.json records a failure to write -------------------------------------------------
mkdir -p fail/particles_000001.vtu  # a directory where the second frame must go: the rename fails
expect_rc 1 "a run whose frame cannot be written" "$demmat" run drop.toml -q -o fail
/usr/bin/python3 - fail/run.json <<'PY' || fail "run.json does not record the I/O failure"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] == "failed", d["status"]
assert "particles_000001.vtu" in d["message"], d["message"]
PY

# --- another thread count on resume is accepted with a warning -----------------------------
expect_rc 137 "killed run (3)" "$demmat" run drop.toml -q -o thr --checkpoint-every 500 --kill-at-step 1200
expect_rc 0 "resume with another thread count" "$demmat" resume thr -q --threads 2
grep -q "no longer bitwise the same" err.txt || { cat err.txt; fail "no warning for another thread count"; }
# --- a run killed before its first checkpoint is recorded as died by the resume that finds none
expect_rc 137 "killed before a checkpoint" "$demmat" run drop.toml -q -o early --kill-at-step 50
/usr/bin/python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['status'] == 'running'" early/run.json ||
  fail "a killed run's run.json should still say running before anything looked at it"
expect_rc 2 "resume without a checkpoint" "$demmat" resume early -q
/usr/bin/python3 - early/run.json early/resume.toml <<'PY' || fail "the dead run is not recorded as died"
import json, sys, tomllib
d = json.load(open(sys.argv[1]))
assert d["status"] == "died", d["status"]
assert "before its first checkpoint" in d["message"], d["message"]
assert d["attempts"][-1]["status"] == "died", d["attempts"]
r = tomllib.load(open(sys.argv[2], "rb"))
assert r["attempts"][-1]["status"] == "died", r["attempts"]
PY
echo PASS
