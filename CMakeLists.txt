cmake_minimum_required(VERSION 3.20)
project(demmat VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEMMAT_NATIVE "Optimise for the build machine (-march=native); off keeps binaries portable" OFF)
option(DEMMAT_TESTS "Build the test suite" ON)
option(DEMMAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEMMAT_FUZZ "Build the libFuzzer targets (clang)" OFF)
option(DEMMAT_PYTHON "Build the Python module (pybind11 from Debian: pybind11-dev, python3-dev)" ON)
option(DEMMAT_MPI "Build with MPI (Open MPI from Debian), so that `mpirun -np N demmat run` runs distributed" ON)
# The contact laws compiled (model/law_choice.hpp, law_compiled): every registered law, or the
# paper's only (6 instantiations of the force loop instead of 49), for quick development builds
# and the fuzzing build; a scenario asking for another law is then refused at load.
set(DEMMAT_LAWS "all" CACHE STRING "Contact laws to compile: all, or paper (the paper's laws only)")
set_property(CACHE DEMMAT_LAWS PROPERTY STRINGS all paper)
if(NOT DEMMAT_LAWS MATCHES "^(all|paper)$")
  message(FATAL_ERROR "DEMMAT_LAWS must be 'all' or 'paper', not '${DEMMAT_LAWS}'")
endif()

# Build-wide modes (every target instrumented alike); warnings and the engine's flags are set per
# target below.
if(DEMMAT_NATIVE)
  add_compile_options(-march=native)
endif()
if(DEMMAT_SANITIZE OR DEMMAT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DEMMAT_FUZZ)
  # instrument the library for coverage-guided fuzzing; the targets add the fuzzer main
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The project's warnings, for its own targets (a consumer of the installed library gets none).
function(demmat_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# the install directories, before any target names them (the engine's install include path)
include(GNUInstallDirs)

find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
# without OpenMP the engine runs every loop on one thread (its parallel loops are pragmas only)
find_package(OpenMP)

# The engine: public headers under include/ (no third-party header among them; OpenMP pragmas only), sources and
# private headers (TOML reading, the force loop, the run driver's internals) under src/.
set(DEMMAT_ENGINE_SOURCES
  src/demmat/core/random.cpp
  src/demmat/core/vec3.cpp
  src/demmat/geometry/mesh.cpp src/demmat/geometry/mesh_builder.cpp src/demmat/geometry/wall.cpp
  src/demmat/model/law_choice.cpp src/demmat/model/material.cpp src/demmat/model/restitution.cpp
  src/demmat/particles/particles.cpp
  src/demmat/neighbor/cell_grid.cpp src/demmat/neighbor/crowded_cells.cpp src/demmat/neighbor/neighbor_search.cpp src/demmat/neighbor/pair_list.cpp
  src/demmat/neighbor/spatial_order.cpp src/demmat/neighbor/wall_list.cpp src/demmat/neighbor/history_keeping.cpp
  src/demmat/integrate/gear5.cpp src/demmat/integrate/integrator.cpp src/demmat/integrate/taylor.cpp
  src/demmat/integrate/velocity_verlet.cpp
  src/demmat/parallel/comm.cpp src/demmat/parallel/decomposition.cpp src/demmat/parallel/domain_exchange.cpp
  src/demmat/parallel/halo.cpp
  src/demmat/sim/body_force.cpp src/demmat/sim/force_pass.cpp src/demmat/sim/force_pass_part0.cpp
  src/demmat/sim/force_pass_part1.cpp src/demmat/sim/force_pass_part2.cpp src/demmat/sim/inserter.cpp
  src/demmat/sim/contact_arrays.cpp src/demmat/sim/observables.cpp src/demmat/sim/pair_tile.cpp
  src/demmat/sim/stage_runner.cpp src/demmat/sim/time_step.cpp src/demmat/sim/world.cpp
  src/demmat/sim/world_checkpoint.cpp src/demmat/sim/world_particles.cpp src/demmat/sim/world_stability.cpp
  src/demmat/io/atomic_file.cpp src/demmat/io/checkpoint.cpp src/demmat/io/csv_series.cpp src/demmat/io/particle_sources.cpp
  src/demmat/io/run_output.cpp src/demmat/io/scenario.cpp src/demmat/io/stl_reader.cpp
  src/demmat/io/toml_reader.cpp src/demmat/io/vtk_frames.cpp src/demmat/io/vtk_writer.cpp
  src/demmat/run/assessment.cpp src/demmat/run/driver.cpp src/demmat/run/output_dir.cpp
  src/demmat/run/resume_file.cpp
  src/demmat/validation/linear_contact_solution.cpp src/demmat/validation/paper_tests.cpp
  src/demmat/validation/released_reading.cpp)
add_library(demmat_engine ${DEMMAT_ENGINE_SOURCES})
add_library(demmat::engine ALIAS demmat_engine)
set_target_properties(demmat_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME demmat
                      POSITION_INDEPENDENT_CODE ON)  # the Python module links it
target_include_directories(demmat_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                         PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_features(demmat_engine PUBLIC cxx_std_20)
target_compile_definitions(demmat_engine PUBLIC DEMMAT_VERSION="${PROJECT_VERSION}")
if(DEMMAT_LAWS STREQUAL "paper")
  # public: law_choice.hpp's dispatch must compile the same set in the engine and its users
  target_compile_definitions(demmat_engine PUBLIC DEMMAT_PAPER_LAWS_ONLY)
endif()
# sqrt may then compile to the bare instruction, with no errno branch; results are unchanged
# (the code never reads errno after a math call)
target_compile_options(demmat_engine PRIVATE -fno-math-errno)
# no fused multiply-add anywhere in the engine: the vectorised pair kernel (sim/pair_tile.cpp)
# gives the scalar law's bits only if neither contracts a * b + c, and a -march=native build
# then gives a portable build's bits too. Private: every law is instantiated in the engine's
# own files (World::contacts included), so a consumer's flags never reach the physics;
# the project's tests and tools (demmat_engine_internal) take it too, for their own arithmetic.
target_compile_options(demmat_engine PRIVATE -ffp-contract=off)
demmat_warnings(demmat_engine)
target_link_libraries(demmat_engine PRIVATE fmt::fmt tomlplusplus::tomlplusplus)
# Google Highway (libhwy-dev): the pair kernel's SIMD, one source for every instruction set,
# chosen at run time for the CPU (HWY_DYNAMIC_DISPATCH)
find_package(hwy REQUIRED)
target_link_libraries(demmat_engine PRIVATE hwy::hwy)
if(OpenMP_CXX_FOUND)
  # public: loops in a public header (core/parallel.hpp) carry its pragmas
  target_link_libraries(demmat_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
if(DEMMAT_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  # only parallel/comm.cpp includes <mpi.h>; the rest of the engine sees demmat::Comm
  target_link_libraries(demmat_engine PRIVATE MPI::MPI_CXX)
  target_compile_definitions(demmat_engine PRIVATE DEMMAT_HAVE_MPI)
endif()

# What the project's own tests and tools see beyond the public API: the private headers and the
# libraries they include.
add_library(demmat_engine_internal INTERFACE)
target_link_libraries(demmat_engine_internal INTERFACE demmat_engine fmt::fmt tomlplusplus::tomlplusplus)
target_compile_options(demmat_engine_internal INTERFACE -ffp-contract=off)
target_include_directories(demmat_engine_internal INTERFACE ${CMAKE_SOURCE_DIR}/src)

add_executable(demmat app/main.cpp app/validate_command.cpp)
target_include_directories(demmat PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(demmat PRIVATE demmat_engine_internal CLI11::CLI11)
demmat_warnings(demmat)
set_target_properties(demmat PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# `cmake --install build --prefix P`: the demmat command, the engine as demmat::engine with its
# headers, and P/lib/cmake/demmat/ for find_package(demmat) (docs/library.md).
include(CMakePackageConfigHelpers)
install(TARGETS demmat RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS demmat_engine EXPORT demmatTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/demmat DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT demmatTargets NAMESPACE demmat:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demmat)
set(DEMMAT_CONFIG_MPI ${DEMMAT_MPI})
set(DEMMAT_CONFIG_OPENMP ${OpenMP_CXX_FOUND})
configure_package_config_file(cmake/demmatConfig.cmake.in ${CMAKE_BINARY_DIR}/demmatConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demmat)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/demmatConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/demmatConfig.cmake ${CMAKE_BINARY_DIR}/demmatConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demmat)

if(DEMMAT_PYTHON)
  add_subdirectory(python)
endif()
if(DEMMAT_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMMAT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
