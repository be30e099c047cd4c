# The tests by level, a folder each: unit/ (the pieces), validation/ (against closed forms, the
# paper's tables and published numbers), integration/ (whole worlds), cli/ (the command line end
# to end, in bash), python/ (the Python module and package). Beside them: fixtures/ (scenario
# files several tests run), support/ (the C++ tests' helpers, LeakSanitizer's suppressions) and
# fuzz/ (libFuzzer targets, added by the top CMakeLists.txt under DEMMAT_FUZZ).
find_package(GTest REQUIRED)
include(GoogleTest)

# demmat_gtest(NAME SOURCES file.cpp... [LABELS label...] [LIBS library...]): a GoogleTest
# executable of the engine's internals and the helpers in support/, each of its tests a CTest test.
# A build of the paper's laws only (-DDEMMAT_LAWS=paper: the sanitizer build, scripts/sanitize.sh)
# refuses every other law with "this build compiles the paper's laws only": a test that meets
# the refusal is reported skipped, not failed (the Release suite runs every law, and the golden
# table pins them all).
if(DEMMAT_LAWS STREQUAL "paper")
  set(DEMMAT_TEST_SKIP_PROPERTIES SKIP_REGULAR_EXPRESSION "compiles the paper's laws only")
endif()
# The same for the tests add_test made in the calling directory (call at its end).
function(demmat_skip_missing_laws)
  get_property(tests DIRECTORY PROPERTY TESTS)
  if(DEMMAT_TEST_SKIP_PROPERTIES AND tests)
    set_tests_properties(${tests} PROPERTIES ${DEMMAT_TEST_SKIP_PROPERTIES})
  endif()
endfunction()

function(demmat_gtest name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LABELS;LIBS;ENVIRONMENT")
  add_executable(${name} ${arg_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_link_libraries(${name} PRIVATE demmat_engine_internal GTest::gtest_main ${arg_LIBS})
  target_compile_definitions(${name} PRIVATE DEMMAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set(properties "")
  if(arg_LABELS)
    list(APPEND properties LABELS "${arg_LABELS}")
  endif()
  if(arg_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${arg_ENVIRONMENT}")
  endif()
  if(DEMMAT_TEST_SKIP_PROPERTIES)
    list(APPEND properties ${DEMMAT_TEST_SKIP_PROPERTIES})
  endif()
  if(properties)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

if(DEMMAT_MPI)
  # The environment of every test under mpirun. Under LeakSanitizer (scripts/sanitize.sh; ignored
  # otherwise): Open MPI keeps allocations for the life of the process, in plug-ins it unloads at
  # MPI_Finalize and in libraries built without frame pointers. The plug-ins stay loaded
  # (disable_dlclose) and stacks are unwound in full (fast_unwind_on_malloc=0), so that the
  # suppressions (support/lsan_mpi.supp) can name them.
  set(DEMMAT_MPI_TEST_ENV "OMPI_MCA_mca_base_component_disable_dlclose=1;PMIX_MCA_mca_base_component_disable_dlclose=1;ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan_mpi.supp:print_suppressions=0")
endif()

add_subdirectory(unit)
add_subdirectory(validation)
add_subdirectory(integration)
add_subdirectory(cli)
if(DEMMAT_PYTHON)
  add_subdirectory(python)
endif()
