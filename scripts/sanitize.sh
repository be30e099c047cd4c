#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer and UndefinedBehaviorSanitizer (gcc) in
# build-asan and runs it. Any sanitizer report fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh > /dev/null
# the Python module is left out: an ASan-built extension needs libasan preloaded into python3.
# -O1 -g1: line tables are all a report needs, and the laws compile faster than at -O2 -g
# (CI's budget), with the sanitizers' checks unchanged. The paper's laws only (DEMMAT_LAWS=paper:
# 6 instantiations of the force loop, not 56): a test that asks for another law is reported
# skipped (tests/CMakeLists.txt); every law runs in the Release suite (scripts/test.sh) and is
# pinned by the golden table.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
      -DDEMMAT_SANITIZE=ON -DDEMMAT_PYTHON=OFF -DDEMMAT_LAWS=paper > /dev/null
cmake --build build-asan -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j "$(nproc)" --timeout 900
