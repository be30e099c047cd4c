#!/usr/bin/env bash
# A second probe of bench/keel_force.sh's result (docs/keel_lammps.md): on the beds it left
# (out/bench/keel_force/s*_E*), demmat with LAMMPS's conventions and LAMMPS's keel: the two
# sheared 1 mm plates of bench/keel_force_lammps.in (its regions flank_l and flank_r, prisms
# with a 2 mm flat at the tip), each an STL mesh wall of its own as each is a fix of its own
# in LAMMPS, so that shape and contact count are LAMMPS's and only the codes differ. Appends
# rows with rule "spring_direction_lammps_keel" to SUMMARY.
# Usage: bench/keel_force_prism.sh SUMMARY [T0 T1 [PENETRATION_S ["SEEDS"]]]   (default: every bed)
set -euo pipefail
cd "$(dirname "$0")/.."
summary=$1; t0=${2:-0.1}; t1=${3:-0.4}; penetration=${4:-0.4}; only=${5:-}
for work in out/bench/keel_force/s*_E*; do
  seed=${work##*/s}; seed=${seed%%_*}; E=${work##*_E}
  if [ -n "$only" ] && [[ " $only " != *" $seed "* ]]; then continue; fi
  dt=$(/usr/bin/python3 -c "print(1e-5 if $E <= 1e6 else 1e-6)")
  G=$(/usr/bin/python3 -c "print(repr($E / 2.4))")
  read -r tipx tipy < "$work/keel.txt"
  # the prisms: origin (xlo, ylo, zlo), edges a = (1 mm, 0, 0), b = (xy, h, 0), c = (0, 0, 30 mm)
  /usr/bin/python3 - "$work" "$tipx" "$tipy" <<'PY'
import math, sys
work, tipx, tipy = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
h = 0.08 * math.cos(math.pi / 6)
def prism(path, xlo, xy):
    o = (xlo, tipy, -0.01)
    a, b, c = (0.001, 0.0, 0.0), (xy, h, 0.0), (0.0, 0.0, 0.03)
    p = lambda i, j, k: tuple(o[n] + i * a[n] + j * b[n] + k * c[n] for n in range(3))
    quads = [((0,0,0),(1,0,0),(1,1,0),(0,1,0)), ((0,0,1),(0,1,1),(1,1,1),(1,0,1)),
             ((0,0,0),(0,0,1),(1,0,1),(1,0,0)), ((0,1,0),(1,1,0),(1,1,1),(0,1,1)),
             ((0,0,0),(0,1,0),(0,1,1),(0,0,1)), ((1,0,0),(1,0,1),(1,1,1),(1,1,0))]
    with open(path, "w") as f:
        f.write("solid flank\n")
        for q in quads:
            v = [p(*ijk) for ijk in q]
            for tri in ((v[0], v[1], v[2]), (v[0], v[2], v[3])):
                f.write("facet normal 0 0 0\nouter loop\n")
                for x in tri:
                    f.write(f"vertex {x[0]!r} {x[1]!r} {x[2]!r}\n")
                f.write("endloop\nendfacet\n")
        f.write("endsolid flank\n")
prism(f"{work}/flank_l.stl", tipx, -0.04)
prism(f"{work}/flank_r.stl", tipx - 0.001, 0.04)
# the scenario: keel.toml with the two rectangles replaced by the two prisms
text = open(f"{work}/keel.toml").read()
head, rest = text.split('name = "keel_left"', 1)
head = head.rsplit("[[walls]]", 1)[0]
stages = rest[rest.index("[[stages]]"):]
walls = "".join(f'[[walls]]\nname = "{n}"\ntype = "stl"\nfile = "{n}.stl"\nmaterial = "lammps_wall"\n\n'
                for n in ("flank_l", "flank_r"))
stages = stages.replace("walls = { keel = { velocity = [0.0, -0.1, 0.0] } }",
                        "walls = { flank_l = { velocity = [0.0, -0.1, 0.0] }, flank_r = { velocity = [0.0, -0.1, 0.0] } }")
open(f"{work}/keel_lammps_shape.toml", "w").write(head + walls + stages)
PY
  out="$work/demmat_lammps_keel"
  start=$(date +%s.%N)
  ./build/demmat run "$work/keel_lammps_shape.toml" --set stages.penetrate.duration=$penetration \
    --set materials.grain.E=$E --set materials.grain.G=$G --set simulation.dt=$dt \
    --set contact.sliding=spring_direction --set contact.tangential_stiffness=mindlin \
    --set output.series_interval=0.001 -q --force -o "$out"
  wall=$(/usr/bin/python3 -c "import time; print(round(time.time() - $start, 1))")
  mean=$(/usr/bin/python3 -c "
import csv
rows = [r for r in csv.DictReader(open('$out/series.csv')) if r['stage'] == 'penetrate' and $t0 <= float(r['time']) <= $t1]
print(sum(float(r['flank_l_fy']) + float(r['flank_r_fy']) for r in rows) / len(rows), len(rows))")
  echo "$seed,$E,demmat,spring_direction_lammps_keel,${mean% *},${mean#* },$wall" >> "$summary"
done
