#!/usr/bin/env bash
# Bad input at the command line: every case is refused with exit 2, a message naming the file
# and what was expected, and nothing written. Scenario files that are pipes or devices, an
# oversized scenario, references to things the scenario does not define, and a huge CSV field
# (whose echo in the message must stay short). Usage: test_bad_input.sh DEMMAT SOURCE_DIR
set -u
demmat=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/lib.sh"
fail() { echo "FAIL: $*"; [ -f "$work/err.txt" ] && head -c 2000 "$work/err.txt"; exit 1; }

# expect_refused NAME CMD...: exit 2 within 20 s, and an error on stderr. Memory is capped so
# that a reader that does not refuse a device fails here instead of exhausting the machine;
# not under AddressSanitizer, whose shadow memory needs terabytes of address space (the cap
# aborts it at start-up: scripts/sanitize.sh sets ASAN_OPTIONS), where the 20 s limit remains.
cap_memory() { [ -n "${ASAN_OPTIONS:-}" ] || ulimit -v 4000000; }
expect_refused() {
  local name=$1; shift
  ( cap_memory; timeout 20 "$@" ) > "$work/out.txt" 2> "$work/err.txt"; rc=$?
  [ "$rc" = 124 ] && fail "$name: hung (killed after 20 s)"
  [ "$rc" = 2 ] || fail "$name: exit $rc, expected 2"
  grep -q "error" "$work/err.txt" || fail "$name: no error message"
}

cat > "$work/base.toml" <<'TOML'
[simulation]
integrator = "verlet"
dt = 1e-5
duration = 0.001
[materials.grain]
E = 1e7
density = 2500.0
[[particles]]
kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.01], [0.0, 0.0, 0.03]]
radius = 0.005
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
TOML
"$demmat" check "$work/base.toml" > /dev/null 2>&1 || fail "the base scenario is not valid"
# the reference checks accept a real scenario with a wall group and place_on_bed
"$demmat" check "$src/examples/keel.toml" > "$work/err.txt" 2>&1 || fail "check examples/keel.toml"

# 6. a FIFO is refused without being opened (opening one with no writer blocks), for check and run
mkfifo "$work/fifo.toml"
for cmd in check run; do
  expect_refused "$cmd FIFO" "$demmat" $cmd "$work/fifo.toml" $([ $cmd = run ] && echo -o "$work/out_fifo")
  grep -q "fifo.toml" "$work/err.txt" || fail "$cmd FIFO: the message does not name the file"
  grep -q "not a regular file" "$work/err.txt" || fail "$cmd FIFO: the message does not say why"
done
[ -e "$work/out_fifo" ] && fail "run FIFO created its output directory"
# ... and a device, which would be read for ever
expect_refused "check /dev/zero" "$demmat" check /dev/zero
grep -q "/dev/zero.*not a regular file" "$work/err.txt" || fail "check /dev/zero: message"
# ... and a scenario above the size cap (a sparse file: no disk used), naming the cap
cp "$work/base.toml" "$work/huge.toml"
truncate -s $((64 * 1024 * 1024 + 1)) "$work/huge.toml"
expect_refused "check oversized scenario" "$demmat" check "$work/huge.toml"
grep -q "huge.toml.*64 MiB" "$work/err.txt" || fail "oversized scenario: the message does not name the cap"

# 8. a reference to a particle id, wall or material the scenario does not define: check
# refuses it, and run refuses it before creating its output directory
bad_ref() {  # NAME FILE KEY
  expect_refused "check $1" "$demmat" check "$2"
  grep -q "$3" "$work/err.txt" || fail "check $1: the message does not name $3"
  expect_refused "run $1" "$demmat" run "$2" -o "$work/out_$1"
  [ -e "$work/out_$1" ] && fail "run $1 created its output directory"
  return 0
}
{ cat "$work/base.toml"; printf '[output]\ntrack = [99999]\n'; } > "$work/track.toml"
bad_ref track "$work/track.toml" "output.track"
{ cat "$work/base.toml"; printf '[output]\ngroups = { both = ["floor", "flor"] }\n'; } > "$work/group.toml"
bad_ref group "$work/group.toml" "output.groups.both"
{ cat "$work/base.toml"; printf '[[stages]]\nduration = 0.001\nplace_on_bed = { walls = ["flor"] }\n'; } \
  > "$work/place.toml"
bad_ref place "$work/place.toml" "place_on_bed.walls"
grep -q "did you mean 'floor'" "$work/err.txt" || fail "place_on_bed: no did-you-mean"
sed '/^name = "floor"/,$ s/material = "grain"/material = "grian"/' "$work/base.toml" > "$work/wallmat.toml"
bad_ref wallmat "$work/wallmat.toml" "walls\[0\].material"

# 10. a 50 MB CSV field is not echoed whole
{ echo "x,y,z,radius"; printf '0,0,0.01,'; head -c 50000000 /dev/zero | tr '\0' '7'; printf 'x\n'; } > "$work/big.csv"
sed 's/^kind = "list"/kind = "csv"\nfile = "big.csv"/; /^positions/d; /^radius = 0.005/d' "$work/base.toml" \
  > "$work/bigcsv.toml"
expect_refused "check big CSV field" "$demmat" check "$work/bigcsv.toml"
grep -q "big.csv:2" "$work/err.txt" || fail "big CSV field: the message does not name the file and line"
grep -q "50000001 bytes" "$work/err.txt" || fail "big CSV field: the message does not give the field's length"
size=$(wc -c < "$work/err.txt")
[ "$size" -lt 1000 ] || fail "big CSV field: a $size-byte error message"

# 11. command-line numbers: NaN and negative intervals refused, the message short and prefixed
# like every other error (CLI11's own said "scenario: File does not exist" with no prefix, let
# "nan" through, and spelt DBL_MAX in 300 digits for -1)
expect_refused "checkpoint-minutes nan" "$demmat" run "$work/base.toml" -o "$work/nan" --checkpoint-minutes nan
grep -q "^demmat: error: --checkpoint-minutes: expected minutes (a finite number >= 0), got 'nan'" "$work/err.txt" ||
  fail "--checkpoint-minutes nan: message"
[ ! -e "$work/nan" ] || fail "--checkpoint-minutes nan: wrote its output directory"
expect_refused "checkpoint-every -1" "$demmat" run "$work/base.toml" -o "$work/neg" --checkpoint-every -1
grep -q "^demmat: error: --checkpoint-every: expected a step count (a whole number >= 0), got '-1'" "$work/err.txt" ||
  fail "--checkpoint-every -1: message"
size=$(wc -c < "$work/err.txt")
[ "$size" -lt 200 ] || fail "--checkpoint-every -1: a $size-byte message"
expect_refused "checkpoint-minutes inf" "$demmat" resume "$work" --checkpoint-minutes inf
expect_refused "missing scenario" "$demmat" check "$work/no_such.toml"
grep -q "^demmat: error: scenario: File does not exist" "$work/err.txt" || fail "missing scenario: no demmat: error: prefix"

# 12. names that would break series.csv, and two stages of one name
printf '[[stages]]\nname = "fill, then settle"\nduration = 0.001\n' | cat "$work/base.toml" - > "$work/comma.toml"
expect_refused "a stage named with a comma" "$demmat" check "$work/comma.toml"
grep -q "stages\[0\].name: 'fill, then settle' holds a comma" "$work/err.txt" || fail "comma in a stage name: message"
printf '[[stages]]\nname = "a"\nduration = 0.001\n[[stages]]\nname = "a"\nduration = 0.001\n' |
  cat "$work/base.toml" - > "$work/twice.toml"
expect_refused "two stages of one name" "$demmat" check "$work/twice.toml"
grep -q "two stages are named 'a'" "$work/err.txt" || fail "two stages of one name: message"

# 13. coincident particles (a duplicated row) are an overlap; a low restitution ends in time
sed 's/\[0.0, 0.0, 0.03\]/[0.0, 0.0, 0.01]/' "$work/base.toml" > "$work/twin.toml"
expect_refused "coincident particles" "$demmat" check "$work/twin.toml"
grep -q "particles 0 and 1 are at the same position" "$work/err.txt" || fail "coincident particles: message"
# (e = 0.02 took 14 s, smaller ones minutes: the calibration ran creeping contacts to its time
# cap; now under a second, and 1e-300 is refused in a few)
every_law "$demmat" && for e in 0.02 1e-300; do
  sed "s/^E = 1e7/E = 1e7\nnu = 0.3\nmu = 0.5\ne = $e/" "$work/base.toml" > "$work/e.toml"
  limit=20; [ "$e" = 0.02 ] && limit=8
  ( timeout $limit "$demmat" check "$work/e.toml" ) > "$work/out.txt" 2> "$work/err.txt"; rc=$?
  [ $rc -eq 124 ] && fail "e = $e: check hung"
  [ "$e" = 0.02 ] && { [ $rc -eq 0 ] || fail "e = 0.02: exit $rc"; }
  [ "$e" = 1e-300 ] && { [ $rc -eq 2 ] && grep -q "no Hertz damping gives a restitution as low as 1e-300" "$work/err.txt" ||
    fail "e = 1e-300: exit $rc"; }
done

echo "all bad-input checks passed"
