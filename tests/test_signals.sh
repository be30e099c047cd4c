#!/usr/bin/env bash
# A stop request delivered twice at once (as `timeout` does: to the command, then to its whole
# process group) is one request: the run stops after its step with a checkpoint and run.json
# status "stopped", every time. Before the fix the second copy was taken as "stop at once" and
# one run in three to six under `timeout` ended without its checkpoint (run.json "running"),
# so twelve tries pass by chance with a probability of about 5 % or less (1.5 s each: the
# run must be stepping, its handlers set, when the signal comes). Usage:
# test_signals.sh DEMMAT
set -u
demmat=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/pour.toml" <<'TOML'
[simulation]
integrator = "verlet"
dt = 1e-5
impact_speed = 0.5
gravity = [0.0, 0.0, -9.81]
duration = 100.0
[materials.grain]
E = 1e7
nu = 0.3
gamma_n = 20.0
mu = 0.4
density = 2500.0
[[particles]]
kind = "lattice"
material = "grain"
region = { min = [0.0, 0.0, 0.0], max = [0.03, 0.03, 0.06] }
radius = { distribution = "uniform", min = 0.0015, max = 0.002 }
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[output]
vtk_interval = 0.01
TOML
failures=0
check() {  # out, how, exit status
    local out=$1 how=$2 rc=$3
    local status
    status=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['status'])" "$out/run.json" 2>/dev/null)
    if [ ! -s "$out/checkpoint.bin" ] || [ "$status" != stopped ] || [ "$rc" -ne 143 ]; then
        echo "FAIL ($how): exit $rc, run.json status '$status', checkpoint $(ls "$out/checkpoint.bin" 2>/dev/null || echo absent)"
        failures=$((failures + 1))
    fi
}
for try in $(seq 12); do
    out=$work/timeout$try
    timeout -s TERM 1.5 "$demmat" run "$work/pour.toml" -q -o "$out" > /dev/null 2>&1
    rc=$?
    # timeout exits 124 when it had to signal; the command's own status is in run.json
    [ "$rc" -eq 124 ] && rc=143
    check "$out" "timeout, try $try" "$rc"
done
[ "$failures" -eq 0 ] && echo "all 12 stops under timeout wrote their checkpoint"
exit $((failures > 0))
