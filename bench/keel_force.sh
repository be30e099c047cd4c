#!/usr/bin/env bash
# The keel-force cross-check of issue 14: demmat against LAMMPS on the same beds. For each seed
# and E, demmat settles the bed of examples/keel.toml (G = E / (2 (1 + nu)), as LAMMPS's
# hertz/material derives it), relaxes it at full stiffness under a light drag (50 1/s, up to
# 0.3 s, until its kinetic energy is below 1e-6 J: the example's 0.05 s under 1000 1/s leaves
# the E = 1e8 bed prestressed, its floor carrying 25 N against a weight of 3.4 N, and it bursts
# when the drag goes) and places the keel; bench/keel_bed.py writes that state for both
# codes; then the keel is driven 0.1 m/s into it for NSTEPS by LAMMPS (bench/keel_force_lammps.in,
# its keel force from two fix store/force) and by demmat with LAMMPS's conventions
# (contact.sliding = "spring_direction", tangential_stiffness = "mindlin", LAMMPS's wall
# stiffness, below) and with the paper's rule (slip_velocity, kohring_mindlin, same walls), all
# velocity Verlet. Each run's mean keel_fy over
# [T0, T1] s goes into SUMMARY (CSV, appended); bench/keel_force_report.py compares them.
# Usage: bench/keel_force.sh "SEEDS" "E_VALUES" [PENETRATION_S [SUMMARY [T0 T1]]]
#   e.g. bench/keel_force.sh "1 2 3 4 5" "1e6 1e8" 0.4 docs/keel_lammps_force.csv 0.1 0.4
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-1}; moduli=${2:-1e8}; penetration=${3:-0.4}; summary=${4:-out/bench/keel_force/summary.csv}
t0=${5:-0.1}; t1=${6:-0.4}
if ! command -v lmp > /dev/null; then
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends lammps openmpi-bin > /dev/null
fi
[ -x build/demmat ] || bash scripts/setup.sh > /dev/null
root=$PWD
[ -f "$summary" ] || echo "seed,E,code,rule,mean_keel_fy_N,samples,wall_s" > "$summary"
mean_between() {  # FILE (time fy columns, header) -> "mean samples"
  awk -v a="$t0" -v b="$t1" 'NR > 1 && $1 >= a && $1 <= b { s += $2; n++ } END { if (n) printf "%.9g %d\n", s / n, n; else print "nan 0" }' "$1"
}
for seed in $seeds; do
  for E in $moduli; do
    dt=$(/usr/bin/python3 -c "print(1e-5 if $E <= 1e6 else 1e-6)")
    G=$(/usr/bin/python3 -c "print(repr($E / 2.4))")
    nsteps=$(/usr/bin/python3 -c "print(round($penetration / $dt))")
    every=$(/usr/bin/python3 -c "print(max(1, round(1e-3 / $dt)))")
    work=out/bench/keel_force/s${seed}_E$E
    rm -rf "$work"; mkdir -p "$work"
    echo "== seed $seed, E = $E Pa: settling the bed and placing the keel"
    ./build/demmat run examples/keel.toml --set simulation.seed=$seed --set materials.grain.E=$E \
      --set materials.grain.G=$G --set simulation.dt=$dt --set stages.penetrate.duration=$dt \
      --set stages.relax.duration=0.3 --set stages.relax.drag=50.0 \
      --set output.contacts=false -q --force -o "$work/bed_run"
    /usr/bin/python3 bench/keel_bed.py "$work/bed_run" 2000 "$work" > /dev/null
    read -r tipx tipy < "$work/keel.txt"
    read -r lcx rcx cy < <(/usr/bin/python3 -c "print($tipx - 0.02, $tipx + 0.02, $tipy + 0.03464)")
    echo "== LAMMPS"
    start=$(date +%s.%N)
    (cd "$work" && lmp -in "$root/bench/keel_force_lammps.in" -var tipx "$tipx" -var tipy "$tipy" \
       -var nsteps "$nsteps" -var E "$E" -var dt "$dt" -var every "$every" -log lammps.log -screen none)
    wall=$(/usr/bin/python3 -c "import time; print(round(time.time() - $start, 1))")
    # its file: "time keel_fx keel_fy" rows after a title line
    awk 'NR > 1 { print $1, $3 }' "$work/keel_force.txt" | sed '1i time fy' > "$work/lammps_fy.txt"
    read -r mean n < <(mean_between "$work/lammps_fy.txt")
    echo "$seed,$E,lammps,spring_direction,$mean,$n,$wall" >> "$summary"
    # LAMMPS's fix wall/gran (hertz/material) takes E* = E / (2 (1 - nu)) for a wall where its
    # pair style takes E / (2 (1 - nu^2)) (fix_wall_gran.cpp; 1 + nu = 1.2 times stiffer), and
    # the same G*: demmat's walls get a material of their own with E_w = E (1 + nu) / (1 - nu)
    # and the grain's G and nu, which mixes with the grain to exactly LAMMPS's wall contact
    /usr/bin/python3 - "$work/keel.toml" "$E" "$G" <<'PY'
import sys
path, E, G = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
text = open("bench/keel_penetrate.toml").read()
head, walls = text.split("[[walls]]", 1)
walls = walls.replace('material = "grain"', 'material = "lammps_wall"')
head += f"[materials.lammps_wall]\nE = {E * 1.2 / 0.8!r}\nnu = 0.20\nG = {G!r}\ngamma_n = 10.0\ngamma_t = 10.0\nmu = 0.3\n\n"
open(path, "w").write(head + "[[walls]]" + walls)
PY
    for rule in spring_direction slip_velocity; do
      stiffness=mindlin; [ $rule = slip_velocity ] && stiffness=kohring_mindlin
      echo "== demmat ($rule, $stiffness)"
      start=$(date +%s.%N)
      ./build/demmat run "$work/keel.toml" --set "walls.keel_left.center=[$lcx, $cy, 0.005]" \
        --set "walls.keel_right.center=[$rcx, $cy, 0.005]" --set stages.penetrate.duration=$penetration \
        --set materials.grain.E=$E --set materials.grain.G=$G --set simulation.dt=$dt \
        --set contact.sliding=$rule --set contact.tangential_stiffness=$stiffness \
        --set output.series_interval=0.001 -q --force -o "$work/demmat_$rule"
      wall=$(/usr/bin/python3 -c "import time; print(round(time.time() - $start, 1))")
      /usr/bin/python3 -c "
import csv, sys
rows = list(csv.DictReader(open('$work/demmat_$rule/series.csv')))
print('time fy')
for r in rows:
    if r['stage'] == 'penetrate': print(r['time'], r['keel_fy'])" > "$work/demmat_${rule}_fy.txt"
      read -r mean n < <(mean_between "$work/demmat_${rule}_fy.txt")
      echo "$seed,$E,demmat,$rule,$mean,$n,$wall" >> "$summary"
    done
  done
done
echo "summary: $summary"
