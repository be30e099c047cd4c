#!/usr/bin/env bash
# Installs the Debian 12 packages demmat needs (only those missing), then configures and builds
# build/ in Release. Run as root on a fresh machine, or as a user with sudo.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake make libfmt-dev libcli11-dev libtomlplusplus-dev libgtest-dev libgmock-dev
          libopenmpi-dev openmpi-bin python3-matplotlib python3-numpy python3-vtk9)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q || echo "setup: apt-get update failed; trying the install with the current lists"
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

build_type=${DEMMAT_BUILD_TYPE:-Release}
cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" > /dev/null
cmake --build build -j "$(nproc)"
