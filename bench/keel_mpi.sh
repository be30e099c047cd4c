#!/usr/bin/env bash
# The keel example (examples/keel.toml at its default, E = 1e6 Pa) on one process and on 2 MPI
# ranks, for several seeds: the mean vertical keel force F_ky over 0.1-0.4 s of penetration of
# each, and the paired difference over the seeds against the seed-to-seed spread. The two runs
# of one seed start from the same bed but part at round-off (the force sums are made in another
# order) and then by chaos, so they are compared as two samples of the same bed's response.
# Usage: bench/keel_mpi.sh [SEEDS...]   (default 1 2 3 4 5)
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${*:-"1 2 3 4 5"}
[ -x build/demmat ] || bash scripts/setup.sh > /dev/null
work=out/bench/keel_mpi
mkdir -p "$work"
for seed in $seeds; do
  ./build/demmat run examples/keel.toml -q --overwrite -o "$work/serial_s$seed" --set simulation.seed=$seed
  OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np 2 ./build/demmat run examples/keel.toml -q \
    --overwrite -o "$work/ranks2_s$seed" --set simulation.seed=$seed
done
/usr/bin/python3 - "$work" $seeds <<'PY'
import csv, statistics, sys
work, seeds = sys.argv[1], sys.argv[2:]
def mean_fky(d):
    rows = list(csv.DictReader(open(f"{d}/series.csv")))
    pen = [r for r in rows if r["stage"] == "penetrate"]
    t0 = float(pen[0]["time"])
    window = [float(r["keel_fy"]) for r in pen if 0.1 <= float(r["time"]) - t0 <= 0.4]
    return statistics.mean(window)
print(f"{'seed':>4s} {'1 process':>12s} {'2 ranks':>12s} {'difference':>11s}")
a, b = [], []
for s in seeds:
    fa, fb = mean_fky(f"{work}/serial_s{s}"), mean_fky(f"{work}/ranks2_s{s}")
    a.append(fa); b.append(fb)
    print(f"{s:>4s} {fa:12.4f} {fb:12.4f} {100 * (fb - fa) / fa:+10.1f}%")
d = [100 * (y - x) / x for x, y in zip(a, b)]
print(f"mean F_ky, N: 1 process {statistics.mean(a):.4f} +- {statistics.stdev(a):.4f} (seed-to-seed sd), "
      f"2 ranks {statistics.mean(b):.4f} +- {statistics.stdev(b):.4f}")
print(f"paired difference 2 ranks - 1 process: {statistics.mean(d):+.1f} % +- {statistics.stdev(d) / len(d) ** 0.5:.1f} % "
      f"(standard error; seed-to-seed sd {100 * statistics.stdev(a) / statistics.mean(a):.1f} %)")
PY
