#!/bin/bash
# The Python package as pip installs it, offline (docs/python.md): into a venv of Debian's
# /usr/bin/python3 (--system-site-packages, for numpy, setuptools and wheel), from this checkout,
# with --no-build-isolation --no-index. setup.py packages the module of the build directory under
# test (DEMMAT_BUILD_DIR), so nothing is compiled twice. Checked: the version pip records is
# CMakeLists.txt's, `pip show` lists it, `import demmat` from outside the source tree takes the
# venv's copy and runs a small scenario, `pip uninstall` removes every file; and
# `cmake --install --component python` gives an importable package too.
#   test_python_package.sh SOURCE_DIR BUILD_DIR CMAKE_VERSION
set -euo pipefail
root=$(cd "$1" && pwd)
build=$(cd "$2" && pwd)
version=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
unset PYTHONPATH PYTHONHOME
# pip as on a fresh machine: no configuration file or PIP_* settings, no cache, no prompt
for v in $(compgen -e | grep '^PIP_' || true); do unset "$v"; done
export PIP_CONFIG_FILE=/dev/null PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1 PIP_NO_INPUT=1
cd "$work"  # outside the source tree: `import demmat` cannot find python/demmat

/usr/bin/python3 -m venv --system-site-packages "$work/venv"
py=$work/venv/bin/python
site=$("$py" -c 'import sysconfig; print(sysconfig.get_path("platlib"))')
case $site in "$work/venv/"*) ;; *) fail "the venv's site-packages is $site";; esac

DEMMAT_BUILD_DIR=$build "$py" -m pip install --no-build-isolation --no-index "$root" > pip_install.log 2>&1 \
  || { cat pip_install.log; fail "pip install"; }
ls "$site" | grep -qx "demmat-$version.dist-info" || { ls "$site"; fail "no demmat-$version.dist-info in $site"; }
"$py" -m pip show demmat > show.log || fail "pip show demmat"
grep -qx "Version: $version" show.log || { cat show.log; fail "pip show: not version $version"; }
grep -qx "Location: $site" show.log || { cat show.log; fail "pip show: not in $site"; }

cat > use.py <<EOF
import importlib.metadata, os, sys
import demmat
assert importlib.metadata.version("demmat") == "$version", importlib.metadata.version("demmat")
assert demmat.__version__ == "$version", demmat.__version__
where = os.path.dirname(demmat.__file__)
assert where == os.path.join("$site", "demmat"), where
for name in ("__init__.py", "__init__.pyi", "py.typed"):
    assert os.path.isfile(os.path.join(where, name)), name
assert os.path.dirname(demmat._demmat.__file__) == where
s = demmat.scenario_from_dict({
    "simulation": {"integrator": "verlet", "dt": 1e-5, "duration": 0.01, "gravity": [0.0, 0.0, -9.81]},
    "materials": {"grain": {"E": 1e7, "nu": 0.3, "gamma_n": 50.0, "mu": 0.3, "density": 2500.0}},
    "particles": [{"kind": "lattice", "material": "grain", "count": 8, "radius": 0.002,
                   "region": {"min": [0.0, 0.0, 0.0], "max": [0.01, 0.01, 0.01]}}],
    "walls": [{"name": "floor", "type": "plane", "point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0],
               "material": "grain"}]}, name="package_test")
w = s.build_world()
z0 = w.positions[:, 2].copy()
w.step(100)
assert (w.positions[:, 2] < z0).all(), "the spheres did not fall"
print("demmat", demmat.__version__, "from", where, "ran", len(z0), "spheres")
EOF
"$py" use.py || fail "the installed package"

# only the venv's site-packages on the path (a copy that scripts/setup.sh installed machine-wide
# stays visible to a --system-site-packages venv): the import must work now and fail afterwards
only_venv=(-I -S -c "import sys; sys.path.insert(0, '$site'); import demmat")
"$py" "${only_venv[@]}" || fail "demmat not importable from the venv's site-packages alone"

"$py" -m pip uninstall -y demmat > uninstall.log 2>&1 || { cat uninstall.log; fail "pip uninstall"; }
left=$(ls "$site" | grep -i demmat || true)
[ -z "$left" ] || fail "pip uninstall left $left in $site"
if "$py" "${only_venv[@]}" 2> import.log; then fail "demmat still importable after pip uninstall"; fi
grep -q "No module named 'demmat'" import.log || { cat import.log; fail "unexpected import error"; }
if "$py" -m pip show demmat 2> /dev/null | grep -q "Location: $site"; then fail "pip show still lists the venv's copy"; fi

# cmake --install: the package's files under the prefix, importable with PYTHONPATH
cmake --install "$build" --component python --prefix "$work/prefix" > install.log || { cat install.log; fail "cmake --install"; }
pkg=$(cd "$work/prefix" && ls -d lib/python3*/site-packages)
PYTHONPATH=$work/prefix/$pkg /usr/bin/python3 -c "
import demmat, os
assert demmat.__file__ == os.path.join('$work/prefix/$pkg', 'demmat', '__init__.py'), demmat.__file__
assert demmat.__version__ == '$version'
assert os.path.isfile(os.path.join(os.path.dirname(demmat.__file__), 'py.typed'))
" || fail "the package cmake --install wrote"
echo "python package test passed"
