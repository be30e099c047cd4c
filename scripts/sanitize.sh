#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer and UndefinedBehaviorSanitizer (gcc) in
# build-asan and runs it. Any sanitizer report fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh > /dev/null
# the Python module is left out: an ASan-built extension needs libasan preloaded into python3
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDEMMAT_SANITIZE=ON -DDEMMAT_PYTHON=OFF > /dev/null
cmake --build build-asan -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j "$(nproc)" --timeout 900
