# The command line end to end, in bash (helpers: lib.sh).

# Exit codes, refusals, outputs read back with VTK (check_run_output.py).
add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:demmat> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 300)

# Bad input at the command line: FIFO, device and oversized scenarios, references to what the
# scenario does not define, huge CSV fields; exit 2 and nothing written.
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bad_input.sh $<TARGET_FILE:demmat> ${CMAKE_SOURCE_DIR})
set_tests_properties(bad_input PROPERTIES TIMEOUT 120)

# Checkpoints: bitwise-exact restart for each integrator, graceful SIGINT, corrupt checkpoints.
add_test(NAME restart_exact COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.sh $<TARGET_FILE:demmat>)
set_tests_properties(restart_exact PROPERTIES TIMEOUT 300)

# Outputs never corrupt: SIGKILL at random moments, every file left behind parses.
add_test(NAME kill_leaves_valid_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_kill.sh $<TARGET_FILE:demmat>)
add_test(NAME signal_twice_is_one_stop COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_signals.sh $<TARGET_FILE:demmat>)
set_tests_properties(kill_leaves_valid_outputs PROPERTIES TIMEOUT 300)

# The output directory: CLI errors exit 2, one process at a time, unfinished runs refused,
# finished ones replaced whole, refused resumes change nothing, attempts recorded.
add_test(NAME run_directory COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_run_dir.sh $<TARGET_FILE:demmat>)
set_tests_properties(run_directory PROPERTIES TIMEOUT 300)

if(DEMMAT_MPI)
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

# The installed library from outside: `cmake --install` into a temporary prefix, then
# examples/cpp built against it with find_package(demmat) and run.
# (Not in the sanitizer build: an instrumented library needs an instrumented consumer.)
if(NOT DEMMAT_SANITIZE)
  add_test(NAME library_out_of_tree COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_library.sh ${CMAKE_BINARY_DIR}
                                            ${CMAKE_SOURCE_DIR} $<TARGET_FILE:demmat>)
  set_tests_properties(library_out_of_tree PROPERTIES TIMEOUT 600)
endif()

demmat_skip_missing_laws()
