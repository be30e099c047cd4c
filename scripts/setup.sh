#!/usr/bin/env bash
# Installs the Debian 12 packages demmat needs (only those missing), configures and builds build/
# in Release, and installs its Python module into /usr/bin/python3 with pip. Run as root on a
# fresh machine, or as a user with sudo.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(g++ cmake make libfmt-dev libcli11-dev libtomlplusplus-dev libhwy-dev libgtest-dev libgmock-dev
          libopenmpi-dev openmpi-bin python3-matplotlib python3-numpy python3-vtk9
          pybind11-dev python3-dev python3-pytest
          python3-pip python3-setuptools python3-wheel python3-venv)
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

# `import demmat` from /usr/bin/python3 (Debian's): pip installs the module just built into its
# site-packages (/usr/local/lib/python3.11/dist-packages), with the metadata that `pip show`,
# importlib.metadata and `pip uninstall` read. The wheel is built offline (--no-build-isolation:
# Debian's setuptools and wheel) as the user running this script, from build/'s module
# (DEMMAT_BUILD_DIR: setup.py runs `cmake --build build --target _demmat`, a no-op after the build
# above, and packages it, so the engine is not compiled twice), then installed as root. Skipped
# when the installed copy is this version and these files, byte for byte.
py=/usr/bin/python3
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
site=$($py -c 'import site; print(site.getsitepackages()[0])')
if [ -e "$site/demmat.pth" ]; then
  # what this script wrote before: build/python of one checkout on every user's path
  "${sudo_cmd[@]}" rm -f "$site/demmat.pth"
  echo "setup: removed $site/demmat.pth (the module is installed by pip now)"
fi
installed_is_built() {
  $py -I - "$(pwd)" <<'EOF'
import importlib.metadata, pathlib, re, sys
root = pathlib.Path(sys.argv[1])
version = re.search(r"project\(\s*demmat\s+VERSION\s+([0-9.]+)", (root / "CMakeLists.txt").read_text()).group(1)
try:
    dist = importlib.metadata.distribution("demmat")
except importlib.metadata.PackageNotFoundError:
    sys.exit(1)
built = {p.name: p for p in (root / "build" / "python" / "demmat").iterdir() if p.is_file()}
installed = {f.name: pathlib.Path(f.locate()) for f in dist.files or [] if f.parent.name == "demmat" and f.name in built}
sys.exit(0 if dist.version == version and installed.keys() == built.keys()
         and all(installed[n].read_bytes() == built[n].read_bytes() for n in built) else 1)
EOF
}
if ! installed_is_built; then
  wheels=build/python-wheel/dist
  rm -rf "$wheels"
  DEMMAT_BUILD_DIR="$(pwd)/build" $py -m pip wheel -q --no-build-isolation --no-index --no-deps \
    --disable-pip-version-check --no-cache-dir -w "$wheels" . > build/python-wheel.log 2>&1 \
    || { cat build/python-wheel.log; echo "setup: building the Python wheel failed (log above)"; exit 1; }
  "${sudo_cmd[@]}" $py -m pip install -q --no-index --no-deps --force-reinstall --break-system-packages \
    --root-user-action=ignore --disable-pip-version-check --no-cache-dir "$wheels"/demmat-*.whl
  installed_is_built || { echo "setup: the installed demmat is not the module in build/python"; exit 1; }
  echo "setup: installed demmat $($py -I -c 'import importlib.metadata as m; print(m.version("demmat"))') into $site (pip show demmat)"
fi
