# The Python module (pytest from Debian over this folder's test_*.py): scenarios, runs against
# the command line byte for byte, views, exceptions, Ctrl-C, checkpoints, reference counting;
# and its examples.
add_test(NAME python_module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_module PROPERTIES TIMEOUT 900
                     ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;DEMMAT_EXE=$<TARGET_FILE:demmat>")
add_test(NAME python_examples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_python_examples.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(python_examples PROPERTIES TIMEOUT 600 ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
# the package as pip installs it offline (pyproject.toml, setup.py): into a venv of /usr/bin/python3 from
# this checkout, packaging this build's module; its version, import from outside, uninstall; and
# `cmake --install --component python`
add_test(NAME python_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_python_package.sh ${CMAKE_SOURCE_DIR}
                                     ${CMAKE_BINARY_DIR} ${PROJECT_VERSION})
set_tests_properties(python_package PROPERTIES TIMEOUT 180)
# under mpirun: demmat.run against `mpirun demmat run`, a distributed World against one process
if(DEMMAT_MPI)
  add_test(NAME python_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_python_mpi.sh $<TARGET_FILE:demmat>
                                   ${MPIEXEC_EXECUTABLE} ${CMAKE_SOURCE_DIR})
  set_tests_properties(python_mpi PROPERTIES TIMEOUT 600 LABELS mpi
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;${DEMMAT_MPI_TEST_ENV}")
endif()

demmat_skip_missing_laws()
