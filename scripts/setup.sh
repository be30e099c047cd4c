#!/usr/bin/env bash
# Installs the Debian 12 packages demmat needs (only those missing), then configures and builds
# build/ in Release. Run as root on a fresh machine, or as a user with sudo.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake make libfmt-dev libcli11-dev libtomlplusplus-dev libhwy-dev libgtest-dev libgmock-dev
          libopenmpi-dev openmpi-bin python3-matplotlib python3-numpy python3-vtk9
          pybind11-dev python3-dev python3-pytest)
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

# `import demmat` from /usr/bin/python3: a .pth file in the system's site-packages names the
# module's build directory (build/python), so the module is the one just built, with no copy.
site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
pth="$site/demmat.pth"
want="$(pwd)/build/python"
if [ "$(cat "$pth" 2>/dev/null)" != "$want" ]; then
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" mkdir -p "$site"
  echo "$want" | "${sudo_cmd[@]}" tee "$pth" > /dev/null
  echo "setup: $pth -> $want (import demmat)"
fi
