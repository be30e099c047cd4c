"""The demmat Python package, built by the project's CMake (pyproject.toml, docs/python.md).

    python -m pip install --no-build-isolation .

The version is CMakeLists.txt's project(demmat VERSION ...), the one the engine compiles in as
demmat.__version__. The package is python/demmat/ (__init__.py, its stubs, py.typed) and the
compiled _demmat, which CMake builds for the interpreter running pip:

- by default in a build directory of its own, build-python/cmake-<interpreter>/: Release, the
  _demmat target only (and the engine it links; no tests, no command line). DEMMAT_CMAKE_ARGS
  adds configure options (e.g. "-DDEMMAT_MPI=OFF -DDEMMAT_NATIVE=ON"); CMAKE_BUILD_PARALLEL_LEVEL
  sets the jobs (default: the CPU count).
- with DEMMAT_BUILD_DIR naming an existing build directory of this checkout (scripts/setup.sh
  passes build/), in that directory: `cmake --build DIR --target _demmat`, a no-op after a full
  build, then its module is packaged, so that the engine is not compiled twice.
"""
import hashlib
import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def cmake_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(\s*demmat\s+VERSION\s+([0-9]+(?:\.[0-9]+)*)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: no project(demmat VERSION ...) to take the version from")
    return match.group(1)


def reused_build_dir():
    value = os.environ.get("DEMMAT_BUILD_DIR")
    return (ROOT / value).resolve() if value else None  # relative: to the source directory


def own_build_dir():
    # one per interpreter (a pyenv python and Debian's get their own configure), shared by the
    # venvs made from one interpreter
    exe = os.path.realpath(sys.executable)
    tag = f"{sys.implementation.cache_tag}-{hashlib.sha1(exe.encode()).hexdigest()[:8]}"
    return ROOT / "build-python" / f"cmake-{tag}"


def cache_value(build_dir, name):
    cache = build_dir / "CMakeCache.txt"
    for line in cache.read_text().splitlines():
        if line.startswith(name + ":"):
            return line.split("=", 1)[1]
    return None


def run(command):
    print("demmat setup.py:", " ".join(shlex.quote(str(c)) for c in command), flush=True)
    subprocess.run([str(c) for c in command], check=True)


class CMakeBuild(build_ext):
    """Builds the _demmat target with CMake and copies the module where setuptools packages it."""

    def build_extension(self, ext):
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        cmake = shutil.which("cmake")
        if not cmake:
            sys.exit("demmat setup.py: cmake not found (Debian: apt-get install cmake; scripts/setup.sh)")
        reused = reused_build_dir()
        if reused:
            build_dir = reused
            if not (build_dir / "CMakeCache.txt").is_file():
                sys.exit(f"demmat setup.py: DEMMAT_BUILD_DIR={build_dir} is not a configured CMake build directory")
            home = cache_value(build_dir, "CMAKE_HOME_DIRECTORY")
            if home and Path(home).resolve() != ROOT:
                sys.exit(f"demmat setup.py: DEMMAT_BUILD_DIR={build_dir} builds {home}, not this checkout ({ROOT})")
            if cache_value(build_dir, "DEMMAT_PYTHON") in ("OFF", "0", "FALSE", "NO"):
                sys.exit(f"demmat setup.py: DEMMAT_BUILD_DIR={build_dir} is configured with -DDEMMAT_PYTHON=OFF")
        else:
            build_dir = own_build_dir()
            configure = [cmake, "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release", "-DDEMMAT_TESTS=OFF",
                         "-DDEMMAT_PYTHON=ON", f"-DPython3_EXECUTABLE={os.path.realpath(sys.executable)}"]
            run(configure + shlex.split(os.environ.get("DEMMAT_CMAKE_ARGS", "")))
        run([cmake, "--build", build_dir, "--target", "_demmat", "--parallel", jobs])
        module = build_dir / "python" / "demmat" / f"_demmat{suffix}"
        if not module.is_file():
            found = sorted(p.name for p in (build_dir / "python" / "demmat").glob("_demmat*"))
            sys.exit(f"demmat setup.py: {build_dir} holds {found or 'no module'}, not _demmat{suffix} for "
                     f"{sys.executable}: it was configured for another interpreter (unset DEMMAT_BUILD_DIR "
                     f"to build one for this one)")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(module, target)
        shutil.copymode(module, target)


# setuptools' own build files (build/lib..., bdist..., demmat.egg-info) stay out of the source
# tree and out of the CMake build directory's own files: beside the reused build's module, or
# in build-python/ (both ignored by git)
_reused = reused_build_dir()
_build_base = (_reused / "python-wheel") if _reused else (ROOT / "build-python" / "setuptools")
_build_base.mkdir(parents=True, exist_ok=True)

setup(
    version=cmake_version(),
    packages=["demmat"],
    package_dir={"demmat": "python/demmat"},
    package_data={"demmat": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("demmat._demmat", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    options={"build": {"build_base": str(_build_base)}, "egg_info": {"egg_base": str(_build_base)}},
)
