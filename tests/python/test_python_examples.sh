#!/bin/bash
# examples/python at a small size: each runs to the end and leaves what it says it leaves.
set -euo pipefail
root=$(cd "$1" && pwd)
cd "$(mktemp -d)"
trap 'rm -rf "$PWD"' EXIT
py=/usr/bin/python3
$py "$root/examples/python/bed_in_code.py" --small
# keel_sweep writes into the checkout's out/: run a copy of the example beside a scratch tree
mkdir -p tree/examples/python tree/scripts
cp "$root/examples/python/keel_sweep.py" tree/examples/python/
cp "$root/examples/keel.toml" tree/examples/
cp -r "$root/scripts/post" tree/scripts/
$py tree/examples/python/keel_sweep.py --small
test -s tree/out/keel_sweep/fig12.png
$py "$root/examples/python/read_outputs.py" tree/out/keel_sweep/E1e+08 | tee read.log
grep -q "completed" read.log
echo "python examples passed"
