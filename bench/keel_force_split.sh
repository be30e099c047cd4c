#!/usr/bin/env bash
# A probe of bench/keel_force.sh's result: on the beds it left (out/bench/keel_force/s*_E*),
# demmat with LAMMPS's conventions and the keel's two flanks as two separate walls (no
# `body = "keel"`), so that a sphere touching both flanks at the tip has two contacts, as it
# has with LAMMPS's two fix wall/gran/region (the double count demmat's one-body keel removed,
# issue 11). Appends rows with rule "spring_direction_two_walls" to SUMMARY.
# Usage: bench/keel_force_split.sh SUMMARY [T0 T1 [PENETRATION_S ["SEEDS"]]]   (default: every bed)
set -euo pipefail
cd "$(dirname "$0")/.."
summary=$1; t0=${2:-0.1}; t1=${3:-0.4}; penetration=${4:-0.4}; only=${5:-}
for work in out/bench/keel_force/s*_E*; do
  seed=${work##*/s}; seed=${seed%%_*}; E=${work##*_E}
  if [ -n "$only" ] && [[ " $only " != *" $seed "* ]]; then continue; fi
  dt=$(/usr/bin/python3 -c "print(1e-5 if $E <= 1e6 else 1e-6)")
  G=$(/usr/bin/python3 -c "print(repr($E / 2.4))")
  read -r tipx tipy < "$work/keel.txt"
  read -r lcx rcx cy < <(/usr/bin/python3 -c "print($tipx - 0.02, $tipx + 0.02, $tipy + 0.03464)")
  # the flanks as two walls; both move with the stage (its `keel` entry named the body)
  sed -e '/^body = "keel"/d' -e 's/walls = { keel = { velocity = \[0.0, -0.1, 0.0\] } }/walls = { keel_left = { velocity = [0.0, -0.1, 0.0] }, keel_right = { velocity = [0.0, -0.1, 0.0] } }/' \
    "$work/keel.toml" > "$work/keel_two_walls.toml"
  out="$work/demmat_two_walls"
  start=$(date +%s.%N)
  ./build/demmat run "$work/keel_two_walls.toml" --set "walls.keel_left.center=[$lcx, $cy, 0.005]" \
    --set "walls.keel_right.center=[$rcx, $cy, 0.005]" --set stages.penetrate.duration=$penetration \
    --set materials.grain.E=$E --set materials.grain.G=$G --set simulation.dt=$dt \
    --set contact.sliding=spring_direction --set contact.tangential_stiffness=mindlin \
    --set output.series_interval=0.001 -q --force -o "$out"
  wall=$(/usr/bin/python3 -c "import time; print(round(time.time() - $start, 1))")
  mean=$(/usr/bin/python3 -c "
import csv
rows = [r for r in csv.DictReader(open('$out/series.csv')) if r['stage'] == 'penetrate' and $t0 <= float(r['time']) <= $t1]
print(sum(float(r['keel_left_fy']) + float(r['keel_right_fy']) for r in rows) / len(rows), len(rows))")
  echo "$seed,$E,demmat,spring_direction_two_walls,${mean% *},${mean#* },$wall" >> "$summary"
done
