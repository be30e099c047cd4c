# The Python module: build/python/demmat/ holds the package (__init__.py and its stubs copied,
# _demmat compiled), so that `import demmat` works with build/python on sys.path (the tests put it
# there with PYTHONPATH). pip installs it (setup.py builds the _demmat target, in a build directory
# of its own or in DEMMAT_BUILD_DIR; scripts/setup.sh installs build/'s into /usr/bin/python3).
# The interpreter: the system's by default, the one the README's set-up installs the module into;
# setup.py passes the one running pip.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_demmat src/module.cpp)
target_link_libraries(_demmat PRIVATE demmat_engine tomlplusplus::tomlplusplus)
demmat_warnings(_demmat)
set(DEMMAT_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/demmat)
set_target_properties(_demmat PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${DEMMAT_PY_PACKAGE})
foreach(file __init__.py __init__.pyi py.typed)
  configure_file(demmat/${file} ${DEMMAT_PY_PACKAGE}/${file} COPYONLY)
endforeach()

# `cmake --install`: the package (component python) into PREFIX/DEMMAT_PYTHON_INSTALL_DIR/demmat, for
# PYTHONPATH=PREFIX/DEMMAT_PYTHON_INSTALL_DIR. Files only: pip (docs/python.md) installs it with the
# metadata that `pip show`, importlib.metadata and `pip uninstall` read.
set(DEMMAT_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install` puts the Python package demmat/, relative to the prefix (or absolute)")
install(TARGETS _demmat LIBRARY DESTINATION ${DEMMAT_PYTHON_INSTALL_DIR}/demmat COMPONENT python)
install(FILES demmat/__init__.py demmat/__init__.pyi demmat/py.typed DESTINATION ${DEMMAT_PYTHON_INSTALL_DIR}/demmat
        COMPONENT python)
