# The Python module: build/python/demmat/ holds the package (__init__.py and its stubs copied,
# _demmat compiled), so that `import demmat` works with build/python on sys.path (scripts/setup.sh
# puts it there with a .pth file in the system's site-packages).
# the system's interpreter, the one the README's set-up points at the module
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
