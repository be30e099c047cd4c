find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the pieces and analytic validation, one executable per level.
add_executable(demmat_unit_tests
  test_materials.cpp test_contact_law.cpp test_walls.cpp test_neighbor.cpp test_world.cpp test_time_step.cpp
  test_stage_runner.cpp test_walton_braun.cpp)
target_link_libraries(demmat_unit_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_unit_tests DISCOVERY_TIMEOUT 60)

add_executable(demmat_validation_tests test_paper_validation.cpp test_linear_solution.cpp)
target_link_libraries(demmat_validation_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_validation_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)

# ParaView output, read back through VTK (tests/check_vtk_output.py, needs python3-vtk9), and
# checkpoint files.
add_executable(demmat_io_tests test_vtk_output.cpp test_checkpoint.cpp)
target_link_libraries(demmat_io_tests PRIVATE demmat_engine_internal GTest::gtest_main)
target_compile_definitions(demmat_io_tests PRIVATE DEMMAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(demmat_io_tests DISCOVERY_TIMEOUT 60)

# STL mesh reader: ASCII/binary detection, error messages, walls, random-bytes robustness.
add_executable(demmat_stl_tests test_stl_reader.cpp)
target_link_libraries(demmat_stl_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_stl_tests DISCOVERY_TIMEOUT 60)

# Scenario files: parsing, overrides, generators and bad input.
add_executable(demmat_scenario_tests test_scenario.cpp)
target_link_libraries(demmat_scenario_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_scenario_tests DISCOVERY_TIMEOUT 60)

# The command line end to end (exit codes, refusals, outputs read back with VTK).
add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:demmat> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 300)

# Bad input at the command line: FIFO, device and oversized scenarios, references to what the
# scenario does not define, huge CSV fields; exit 2 and nothing written.
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_input.sh $<TARGET_FILE:demmat> ${CMAKE_SOURCE_DIR})
set_tests_properties(bad_input PROPERTIES TIMEOUT 120)

# Post-processing scripts (eq 47 filter against analytic results, plot smoke tests).
add_test(NAME postprocessing COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_postprocessing.py)
set_tests_properties(postprocessing PROPERTIES TIMEOUT 300)

# Periodic boundaries on one process (ghost images through parallel/halo.hpp).
add_executable(demmat_periodic_tests test_periodic.cpp)
target_link_libraries(demmat_periodic_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_periodic_tests DISCOVERY_TIMEOUT 60)

# Determinism across repeated runs and thread counts.
add_executable(demmat_determinism_tests test_determinism.cpp)
target_link_libraries(demmat_determinism_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_determinism_tests DISCOVERY_TIMEOUT 60)

# Friction benchmarks with rigid-body closed forms (incline rolling/sliding, oblique impact).
add_executable(demmat_friction_tests test_friction_benchmarks.cpp)
target_link_libraries(demmat_friction_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_friction_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)

# Checkpoints: bitwise-exact restart for each integrator, graceful SIGINT, corrupt checkpoints.
add_test(NAME restart_exact COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.sh $<TARGET_FILE:demmat>)
set_tests_properties(restart_exact PROPERTIES TIMEOUT 300)

# Integrator orders on a smooth damped contact and one Gear step against eqs 33-41.
add_executable(demmat_integrator_tests test_integrator_orders.cpp)
target_link_libraries(demmat_integrator_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_integrator_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)

# Outputs never corrupt: SIGKILL at random moments, every file left behind parses.
add_test(NAME kill_leaves_valid_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_kill.sh $<TARGET_FILE:demmat>)
add_test(NAME signal_twice_is_one_stop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_signals.sh $<TARGET_FILE:demmat>)
set_tests_properties(kill_leaves_valid_outputs PROPERTIES TIMEOUT 300)

# Particles leaving the domain.
add_executable(demmat_domain_tests test_domain.cpp)
target_link_libraries(demmat_domain_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_domain_tests DISCOVERY_TIMEOUT 60)

# The output directory: CLI errors exit 2, one process at a time, unfinished runs refused,
# finished ones replaced whole, refused resumes change nothing, attempts recorded.
add_test(NAME run_directory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_run_dir.sh $<TARGET_FILE:demmat>)
set_tests_properties(run_directory PROPERTIES TIMEOUT 300)

# Mesh walls: a mesh or a tool of several faces is one wall, contacts per closest feature.
add_executable(demmat_mesh_tests test_mesh_wall.cpp)
target_link_libraries(demmat_mesh_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_mesh_tests DISCOVERY_TIMEOUT 60)

# Walls that turn and move along profiles: closed forms, omega x r, axis torque, a drum.
add_executable(demmat_wall_motion_tests test_wall_motion.cpp)
target_link_libraries(demmat_wall_motion_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_wall_motion_tests DISCOVERY_TIMEOUT 60)

# The contact law's choices beyond the paper (sliding rule, normal force clipping, lever arm,
# tangential stiffness) against closed forms and independent re-implementations.
add_executable(demmat_law_tests test_law_choices.cpp)
target_link_libraries(demmat_law_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_law_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)

# The golden table of the laws (tests/data/law_golden.csv): every compiled law on a small probe,
# on the scalar loop and the vectorised kernel, one and two threads, against stored values.
# Its 84 two-thread runs are short (200 steps): passive waiting keeps an idle thread from
# spinning against a loaded machine's other work (which made a run up to 50 times slower).
add_executable(demmat_golden_tests test_law_golden.cpp)
target_link_libraries(demmat_golden_tests PRIVATE demmat_engine_internal GTest::gtest_main)
target_compile_definitions(demmat_golden_tests PRIVATE DEMMAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(demmat_golden_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive")

# Insertion during a run: counts and masses by time t, no overlap at insertion, a full region's
# shortfall, same seed same bits, a restore mid-pour bitwise.
add_executable(demmat_insertion_tests test_insertion.cpp)
target_link_libraries(demmat_insertion_tests PRIVATE demmat_engine_internal GTest::gtest_main)
gtest_discover_tests(demmat_insertion_tests DISCOVERY_TIMEOUT 60)

# Rolling resistance and cohesion against closed forms; the energy budget's balance.
add_executable(demmat_model_tests test_rolling_cohesion.cpp test_energy_budget.cpp test_pair_tile.cpp)
# hwy: test_pair_tile runs the kernel on every instruction set this CPU has (SetSupportedTargetsForTest)
target_link_libraries(demmat_model_tests PRIVATE demmat_engine_internal GTest::gtest_main hwy::hwy)
gtest_discover_tests(demmat_model_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)

# Distributed runs against the serial program, under mpirun on 2, 3 and 4 ranks (the CI machine
# has 2 cores: oversubscribed, one OpenMP thread per rank).
if(DEMMAT_MPI)
  # Under LeakSanitizer (scripts/sanitize.sh; ignored otherwise): Open MPI keeps allocations for
  # the life of the process, in plug-ins it unloads at MPI_Finalize and in libraries built
  # without frame pointers. The plug-ins stay loaded (disable_dlclose) and stacks are unwound
  # in full (fast_unwind_on_malloc=0), so that the suppressions (lsan_mpi.supp) can name them.
  set(DEMMAT_MPI_TEST_ENV "OMPI_MCA_mca_base_component_disable_dlclose=1;PMIX_MCA_mca_base_component_disable_dlclose=1;ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_mpi.supp:print_suppressions=0")
  add_executable(demmat_mpi_tests test_mpi_world.cpp)
  target_link_libraries(demmat_mpi_tests PRIVATE demmat_engine_internal GTest::gtest)
  foreach(ranks 2 3 4)
    add_test(NAME mpi_world_np${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
                     $<TARGET_FILE:demmat_mpi_tests>)
    set_tests_properties(mpi_world_np${ranks} PROPERTIES TIMEOUT 600 LABELS mpi
                         ENVIRONMENT "OMP_NUM_THREADS=1;${DEMMAT_MPI_TEST_ENV}")
  endforeach()
  # the command line under mpirun: outputs, errors, kill / SIGTERM / rank death and resume
  add_test(NAME mpi_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_cli.sh $<TARGET_FILE:demmat> ${MPIEXEC_EXECUTABLE})
  add_test(NAME mpi_grid COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_grid.sh $<TARGET_FILE:demmat> ${MPIEXEC_EXECUTABLE})
  set_tests_properties(mpi_grid PROPERTIES TIMEOUT 300 LABELS mpi ENVIRONMENT "${DEMMAT_MPI_TEST_ENV}")
  set_tests_properties(mpi_cli PROPERTIES TIMEOUT 900 LABELS mpi
                       ENVIRONMENT "${DEMMAT_MPI_TEST_ENV}")
endif()

# The keel study's scripts at a small size (scripts/keel_study.py run, collect, report). Not in
# the sanitizer build: it tests the scripts' plumbing, and its eight runs take over 5 minutes
# under ASan while the engine paths they take are the other tests'.
if(NOT DEMMAT_SANITIZE)
  add_test(NAME keel_study_scripts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_keel_study.sh $<TARGET_FILE:demmat> ${CMAKE_SOURCE_DIR})
  set_tests_properties(keel_study_scripts PROPERTIES TIMEOUT 300)
endif()

# The Python module (tests/python, pytest from Debian): scenarios, runs against the command line
# byte for byte, views, exceptions, Ctrl-C, checkpoints, reference counting; and its examples.
if(DEMMAT_PYTHON)
  add_test(NAME python_module COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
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
endif()

# The installed library from outside: `cmake --install` into a temporary prefix, then
# examples/cpp built against it with find_package(demmat) and run.
# (Not in the sanitizer build: an instrumented library needs an instrumented consumer.)
if(NOT DEMMAT_SANITIZE)
  add_test(NAME library_out_of_tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_library.sh ${CMAKE_BINARY_DIR}
                                            ${CMAKE_SOURCE_DIR} $<TARGET_FILE:demmat>)
  set_tests_properties(library_out_of_tree PROPERTIES TIMEOUT 600)
endif()
