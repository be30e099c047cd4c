# Sourced by bench/run.sh and bench/ab.sh: problem (b)'s box for nx x ny x nz spheres.
# box_setup NX NY NZ NSETTLE NDENSE sets `work` (out/bench/NXxNYxNZ, with lattice.csv and
# box.toml written there) and `sets`, the --set options that size the walls to the lattice
# (spacing 2.04 R, lid at 1.3 times the lattice's height) and the two stages to the step counts
# (dt = 1e-5 s).
box_setup() {
  local nx=$1 ny=$2 nz=$3 nsettle=$4 ndense=$5 lx ly lz ts td
  work=out/bench/${nx}x${ny}x${nz}
  mkdir -p "$work"
  /usr/bin/python3 bench/make_lattice.py "$nx" "$ny" "$nz" "$work/lattice.csv"
  cp bench/box_lammps_equivalent.toml "$work/box.toml"
  read -r lx ly lz ts td < <(/usr/bin/python3 -c "sp=0.00204; print($nx*sp, $ny*sp, $nz*sp*1.3, $nsettle*1e-5, $ndense*1e-5)")
  # walls are an array of tables: --set walls.NAME.key picks the entry by name
  sets=(--set "walls.x_high.point=[$lx, 0.0, 0.0]" --set "walls.y_high.point=[0.0, $ly, 0.0]"
        --set "walls.lid.point=[0.0, 0.0, $lz]" --set "stages.settle.duration=$ts" --set "stages.dense.duration=$td")
}
