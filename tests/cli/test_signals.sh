#!/usr/bin/env bash
# A stop request delivered twice at once is one request: the run stops after its step with a
# checkpoint, run.json status "stopped" and exit 143, every time. `timeout` delivers it so: it
# signals the command, then the command's whole process group. Before the fix the second copy
# was taken as "stop at once", and one run in three to six under `timeout` ended without its
# checkpoint (run.json left "running"). The run here is started in its own process group and
# signalled as `timeout` does it, once it is stepping (so a slow start, as under the
# sanitizers, cannot make the signal come before the handlers are set). The build before the
# fix failed 2 of 12 such tries; 30 tries pass by chance with a probability of 0.4 % (5/6 a
# try) or less. Usage: test_signals.sh DEMMAT
set -u
demmat=$1
. "$(dirname "$0")/lib.sh"
scenario=$fixtures/pour.toml
[ -f "$scenario" ] || { echo "FAIL: no $scenario"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tries=30
failures=0
for try in $(seq "$tries"); do
    out=$work/stop$try
    setsid "$demmat" run "$scenario" -q -o "$out" > /dev/null 2>&1 &
    pid=$!
    for _ in $(seq 600); do [ -s "$out/series.csv" ] && [ "$(wc -l < "$out/series.csv")" -gt 3 ] && break; sleep 0.05; done
    # as timeout does: the command, then its process group (setsid made the command its leader)
    kill -TERM "$pid"; kill -TERM -- "-$pid" 2> /dev/null
    wait "$pid"
    rc=$?
    status=$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['status'])" "$out/run.json" 2>/dev/null)
    if [ ! -s "$out/checkpoint.bin" ] || [ "$status" != stopped ] || [ "$rc" -ne 143 ]; then
        echo "FAIL (try $try): exit $rc, run.json status '$status', checkpoint $([ -s "$out/checkpoint.bin" ] && echo written || echo absent)"
        failures=$((failures + 1))
    fi
done
[ "$failures" -eq 0 ] && echo "all $tries stops wrote their checkpoint"
exit $((failures > 0))
