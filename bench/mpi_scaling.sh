#!/usr/bin/env bash
# Strong scaling on benchmark problem (b) (bench/run.sh's settling box, the same initial state as
# LAMMPS's bench/lammps-settle.in): demmat and LAMMPS on 1 and 2 MPI ranks in the same bench run,
# demmat also as the serial build (-DDEMMAT_MPI=OFF, build-nompi/), as the MPI build on one rank,
# and as 1 rank x 2 OpenMP threads. Velocity Verlet, one thread a rank unless said. Prints
# microseconds per particle-step per phase, the ratios against LAMMPS with as many processes,
# the speed-up of 2 ranks over 1, and from demmat's run.json the ghosts, the load imbalance and
# the time in halo communication and in rebuilds with migration.
# Usage: bench/mpi_scaling.sh [nx ny nz nsettle ndense [REPEATS]]   (default 69 69 21 3000 1500 1:
#   99,981 spheres). REPEATS > 1 reports the median of each demmat configuration.
set -euo pipefail
cd "$(dirname "$0")/.."
nx=${1:-69}; ny=${2:-69}; nz=${3:-21}; nsettle=${4:-3000}; ndense=${5:-1500}; repeats=${6:-1}
if ! command -v lmp > /dev/null || [ ! -x /usr/bin/time ]; then
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends lammps openmpi-bin time > /dev/null
fi
[ -x build/demmat ] || bash scripts/setup.sh > /dev/null
if [ ! -x build-nompi/demmat ]; then
  cmake -S . -B build-nompi -DDEMMAT_MPI=OFF -DDEMMAT_TESTS=OFF > /dev/null
  cmake --build build-nompi -j "$(nproc)" --target demmat > /dev/null
fi
root=$PWD
work=out/bench/mpi_${nx}x${ny}x${nz}
mkdir -p "$work"
rm -rf "$work"/demmat_* "$work"/lammps_*
/usr/bin/python3 bench/make_lattice.py "$nx" "$ny" "$nz" "$work/lattice.csv"
cp bench/box_lammps_equivalent.toml "$work/box.toml"
read -r lx ly lz ts td < <(/usr/bin/python3 -c "sp=0.00204; print($nx*sp, $ny*sp, $nz*sp*1.3, $nsettle*1e-5, $ndense*1e-5)")
sets=(--set "walls.x_high.point=[$lx, 0.0, 0.0]" --set "walls.y_high.point=[0.0, $ly, 0.0]"
      --set "walls.lid.point=[0.0, 0.0, $lz]" --set "stages.settle.duration=$ts" --set "stages.dense.duration=$td"
      --set simulation.integrator=verlet -q --force)
# (dt = 1e-5 s is the benchmark's, LAMMPS's too: above T_c/30 here, so demmat warns; --force)
mpi() { local n=$1; shift; OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$n" "$@"; }
for ranks in 1 2; do
  echo "== LAMMPS ($ranks MPI rank(s))"
  (cd "$work" && mpi "$ranks" lmp -in "$root/bench/lammps_bed.in" -var input "$root/bench/lammps-settle.in" \
     -var nx "$nx" -var ny "$ny" -var nz "$nz" -var nsettle "$nsettle" -var ndense "$ndense" \
     -log "lammps_r$ranks.log" -screen none) || echo "LAMMPS failed (see $work/lammps_r$ranks.log)"
done
for repeat in $(seq "$repeats"); do
  echo "== demmat, run $repeat of $repeats: serial build; MPI build plain, under mpirun -np 1 and -np 2; 1 rank x 2 threads"
  ./build-nompi/demmat run "$work/box.toml" "${sets[@]}" -o "$work/demmat_serial.r$repeat"
  ./build/demmat run "$work/box.toml" "${sets[@]}" -o "$work/demmat_plain.r$repeat"
  mpi 1 ./build/demmat run "$work/box.toml" "${sets[@]}" -o "$work/demmat_r1.r$repeat"
  mpi 2 ./build/demmat run "$work/box.toml" "${sets[@]}" -o "$work/demmat_r2.r$repeat"
  ./build/demmat run "$work/box.toml" "${sets[@]}" --threads 2 -o "$work/demmat_t2.r$repeat"
done
/usr/bin/python3 - "$work" <<'PY'
import glob, json, re, statistics, sys
work = sys.argv[1]
def lammps(r):
    log = open(f"{work}/lammps_r{r}.log").read()
    loops = re.findall(r"Loop time of ([0-9.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", log)
    # the timed runs: settle then dense (a last `run 0` prints a loop of 0 steps)
    loops = [l for l in loops if int(l[2]) > 0]
    return {ph: float(t) / int(s) / int(n) * 1e6 for ph, (t, _, s, n) in zip(("settle", "dense"), loops[:2])}
def demmat(tag):
    runs = [json.load(open(f)) for f in sorted(glob.glob(f"{work}/demmat_{tag}.r*/run.json"))]
    n = runs[0]["derived"]["particles"]
    out = {}
    for ph in ("settle", "dense"):
        us = [next(s for s in r["stages"] if s["name"] == ph) for r in runs]
        out[ph] = statistics.median(s["wall_time_s"] / s["steps"] / n * 1e6 for s in us)
    p = runs[0]["performance"]
    out["ghosts"] = p.get("ghosts", 0) / n
    out["imbalance"] = p.get("load_imbalance", 1.0)
    out["halo"] = statistics.median(r["performance"].get("halo_time_s", 0) / r["performance"]["wall_time_s"] for r in runs)
    out["rebuild"] = statistics.median(r["performance"].get("rebuild_time_s", 0) / r["performance"]["wall_time_s"] for r in runs)
    out["runs"] = len(runs)
    return out, n
l1, l2 = lammps(1), lammps(2)
rows = {t: demmat(t)[0] for t in ("serial", "plain", "r1", "r2", "t2")}
n = demmat("serial")[1]
print(f"\n{n} spheres; us per particle-step (median of {rows['serial']['runs']} demmat runs)")
print(f"{'code':32s} {'settle':>8s} {'dense':>8s} {'vs LAMMPS same procs':>22s} {'ghosts/N':>9s} {'imbalance':>9s} {'halo':>6s} {'rebuild':>7s}")
print(f"{'LAMMPS 1 rank':32s} {l1['settle']:8.4f} {l1['dense']:8.4f}")
print(f"{'LAMMPS 2 ranks':32s} {l2['settle']:8.4f} {l2['dense']:8.4f}   speed-up {l1['settle']/l2['settle']:.2f} / {l1['dense']/l2['dense']:.2f}")
names = {"serial": "demmat serial build", "plain": "demmat MPI build, plain run", "r1": "demmat MPI build, mpirun -np 1",
         "r2": "demmat 2 ranks", "t2": "demmat 1 rank x 2 threads"}
for t, r in rows.items():
    ref = l2 if t in ("r2", "t2") else l1
    print(f"{names[t]:32s} {r['settle']:8.4f} {r['dense']:8.4f} {r['settle']/ref['settle']:10.2f} {r['dense']/ref['dense']:10.2f} "
          f"{r['ghosts']:9.3f} {r['imbalance']:9.3f} {100*r['halo']:5.1f}% {100*r['rebuild']:6.1f}%")
s, p1, p2 = rows["serial"], rows["r1"], rows["r2"]
print(f"\nMPI build on 1 rank / serial build: settle {p1['settle']/s['settle']:.3f}, dense {p1['dense']/s['dense']:.3f}")
print(f"2 ranks speed-up over 1 rank (ratio of medians): settle {p1['settle']/p2['settle']:.2f}, dense {p1['dense']/p2['dense']:.2f}")
# the runs of one repeat follow each other within minutes: their ratios are steadier than the
# medians on a machine whose speed drifts by 30 % between runs
def per_step(tag, rep, ph):
    r = json.load(open(f"{work}/demmat_{tag}.r{rep}/run.json"))
    s = next(s for s in r["stages"] if s["name"] == ph)
    return s["wall_time_s"] / s["steps"]
reps = range(1, rows["serial"]["runs"] + 1)
for a, b, what in (("r1", "r2", "2 ranks over mpirun -np 1"), ("serial", "r2", "2 ranks over the serial build"),
                   ("serial", "r1", "serial build over mpirun -np 1")):
    ratios = {ph: [per_step(a, k, ph) / per_step(b, k, ph) for k in reps] for ph in ("settle", "dense")}
    print(f"{what}, per repeat: " + ", ".join(f"{x:.2f} / {y:.2f}" for x, y in zip(ratios['settle'], ratios['dense'])) +
          f"; median {statistics.median(ratios['settle']):.2f} / {statistics.median(ratios['dense']):.2f}")
PY
