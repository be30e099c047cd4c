#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (+ ASan/UBSan) in build-fuzz and runs each for
# SECONDS (default 60) from a seed corpus: examples/*.toml for the scenario parser, the STL
# files under tests/fuzz/stl_seeds for the STL reader. A crash, hang, leak or sanitizer report
# fails the script and leaves the input in out/fuzz/. Usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
packages=(clang-14 libclang-rt-14-dev libomp-14-dev)
missing=()
for p in "${packages[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=(); [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# -O1 -g1, as scripts/sanitize.sh: line tables for the reports, a faster build; the paper's laws
# only (a scenario asking for another is refused at [contact], after which it parses no further)
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_CXX_COMPILER=clang++-14 \
      -DDEMMAT_FUZZ=ON -DDEMMAT_TESTS=OFF -DDEMMAT_PYTHON=OFF -DDEMMAT_LAWS=paper > /dev/null
cmake --build build-fuzz -j "$(nproc)" --target fuzz_scenario fuzz_stl
mkdir -p out/fuzz/corpus_scenario out/fuzz/corpus_stl
cp examples/*.toml bench/*.toml out/fuzz/corpus_scenario/
cp tests/fuzz/stl_seeds/* out/fuzz/corpus_stl/
for target in scenario stl; do
  echo "fuzzing $target for $seconds s"
  status=0
  ./build-fuzz/tests/fuzz/fuzz_$target -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
      -artifact_prefix=out/fuzz/ -print_final_stats=1 out/fuzz/corpus_$target > out/fuzz/$target.log 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    # libFuzzer exits 70 on a timeout, 71 on running out of memory, 1 or 77 on a crash
    echo "fuzz_$target failed (exit $status); the input that did it is in out/fuzz/ (crash-*, timeout-*, oom-*):"
    tail -60 out/fuzz/$target.log
    for f in out/fuzz/crash-* out/fuzz/timeout-* out/fuzz/oom-* out/fuzz/leak-*; do
      [ -f "$f" ] && { echo "--- $f"; head -c 4000 "$f"; echo; }
    done
    exit "$status"
  fi
  tail -4 out/fuzz/$target.log
done
