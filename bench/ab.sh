#!/usr/bin/env bash
# Two demmat builds timed in turn on problem (b)'s box (bench/run.sh), A then B, RUNS times: this
# VM's speed drifts by 10-20 % within minutes, and runs taken in turn share the drift where runs
# taken one build after the other do not. Prints each run's stage times, the medians and B / A per
# stage, and whether the two builds wrote the same series.csv (a change meant to keep the bits).
# Usage: bench/ab.sh BIN_A BIN_B [nx ny nz nsettle ndense [THREADS [RUNS]]]
#   defaults: 69 69 21 4000 1000 2 3 (the first 5000 steps of the 10^5 box, two threads)
# Build B beside A, e.g. `git worktree add /tmp/a HEAD~1 && cmake -S /tmp/a -B /tmp/a/build
# -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/a/build -j2 --target demmat`.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then sed -n '2,9p' "$0" >&2; exit 2; fi
bin_a=$(realpath "$1"); bin_b=$(realpath "$2")
for bin in "$bin_a" "$bin_b"; do [ -x "$bin" ] || { echo "ab.sh: $bin is not an executable" >&2; exit 2; }; done
nx=${3:-69}; ny=${4:-69}; nz=${5:-21}; nsettle=${6:-4000}; ndense=${7:-1000}; threads=${8:-2}; runs=${9:-3}
source bench/box_setup.sh
box_setup "$nx" "$ny" "$nz" "$nsettle" "$ndense"
rm -rf "$work"/ab_*
for run in $(seq "$runs"); do
  for side in a b; do
    bin=$bin_a; [ "$side" = b ] && bin=$bin_b
    echo "== $side, run $run of $runs"
    "$bin" run "$work/box.toml" "${sets[@]}" --threads "$threads" -q --force -o "$work/ab_${side}_$run" 2> /dev/null
  done
done
/usr/bin/python3 - "$work" "$runs" <<'PY'
import json, statistics, sys, filecmp
work, runs = sys.argv[1], int(sys.argv[2])
def stages(side, run):
    return {s["name"]: s["wall_time_s"] for s in json.load(open(f"{work}/ab_{side}_{run}/run.json"))["stages"]}
times = {side: [stages(side, r) for r in range(1, runs + 1)] for side in "ab"}
for name in times["a"][0]:
    a = [t[name] for t in times["a"]]; b = [t[name] for t in times["b"]]
    print(f"{name:>8}: A {' '.join(f'{x:.2f}' for x in a)} s, B {' '.join(f'{x:.2f}' for x in b)} s;"
          f" medians {statistics.median(a):.2f} / {statistics.median(b):.2f} s, B / A = {statistics.median(b) / statistics.median(a):.3f}")
same = all(filecmp.cmp(f"{work}/ab_a_{r}/series.csv", f"{work}/ab_b_{r}/series.csv", shallow=False) for r in range(1, runs + 1))
print("series.csv: " + ("the same bits" if same else "DIFFERENT"))
PY
