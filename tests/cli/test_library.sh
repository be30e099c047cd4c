#!/bin/bash
# The engine as an installed CMake package: install the build into a temporary prefix, build
# examples/cpp against it (find_package(demmat), target demmat::engine), run its two drivers:
# a world built in code checked against closed forms, and a scenario run through the library's
# driver, whose files must be the command line's byte for byte.
set -euo pipefail
build=$1
root=$2
exe=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$work/prefix" > /dev/null
test -f "$work/prefix/lib/cmake/demmat/demmatConfig.cmake" || fail "no demmatConfig.cmake installed"
test -f "$work/prefix/include/demmat/sim/world.hpp" || fail "no public headers installed"
# only the standard library's headers and demmat's own: a consumer needs no toml++, fmt, CLI11,
# Highway, pybind11, MPI or OpenMP headers (contact_pass.hpp, public then, included
# <hwy/cache_control.h>). The C++ library's names have neither a folder nor an extension.
third_party=$(grep -rhoE '#include [<"][^>"]*[>"]' "$work/prefix/include" | grep -vE '#include [<"]demmat/' |
              grep -E '[/.]' | sort -u || true)
# and no private header of the engine's (the force loop stays under src/)
for private in sim/contact_pass.hpp sim/force_pass.hpp sim/pair_tile.hpp; do
  test ! -e "$work/prefix/include/demmat/$private" || fail "the private header $private is installed"
done
[ -z "$third_party" ] || fail "installed headers include third-party headers: $third_party"
# and no compile flag of the engine's is forced on a consumer (-ffp-contract=off was public)
if grep -q "ffp-contract" "$work/prefix/lib/cmake/demmat/"*.cmake; then
  fail "the exported target passes -ffp-contract to its consumers"
fi
cmake -S "$root/examples/cpp" -B "$work/driver" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$work/driver" -j 2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; fail "the driver did not build"; }
"$work/driver/bouncing_sphere" | tee "$work/bounce.log"
grep -qx ok "$work/bounce.log" || fail "bouncing_sphere"

small=(particles.0.count=150 stages.settle.duration=0.3 stages.penetrate.duration=0.05)
"$work/driver/run_scenario" "$root/examples/keel.toml" "$work/lib" "${small[@]}"
sets=()
for s in "${small[@]}"; do sets+=(--set "$s"); done
"$exe" run "$root/examples/keel.toml" -q -o "$work/cli" "${sets[@]}"
for f in "$work/cli"/*; do
  name=$(basename "$f")
  case $name in run.json|resume.toml) continue;; esac
  cmp -s "$f" "$work/lib/$name" || fail "$name differs between the library's run and the command line's"
done
echo "library test passed"
