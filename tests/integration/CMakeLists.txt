# Integration: whole worlds run for many steps.

# Periodic boundaries on one process (ghost images through parallel/halo.hpp).
demmat_gtest(demmat_periodic_tests SOURCES test_periodic.cpp)

# Determinism across repeated runs and thread counts.
demmat_gtest(demmat_determinism_tests SOURCES test_determinism.cpp)

# Particles leaving the domain.
demmat_gtest(demmat_domain_tests SOURCES test_domain.cpp)

# Insertion during a run: counts and masses by time t, no overlap at insertion, a full region's
# shortfall, same seed same bits, a restore mid-pour bitwise.
demmat_gtest(demmat_insertion_tests SOURCES test_insertion.cpp)

# Distributed runs against the serial program, under mpirun on 2, 3 and 4 ranks (the CI machine
# has 2 cores: oversubscribed, one OpenMP thread per rank).
if(DEMMAT_MPI)
  add_executable(demmat_mpi_tests test_mpi_world.cpp)
  target_include_directories(demmat_mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
  target_link_libraries(demmat_mpi_tests PRIVATE demmat_engine_internal GTest::gtest)
  foreach(ranks 2 3 4)
    add_test(NAME mpi_world_np${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
                     $<TARGET_FILE:demmat_mpi_tests>)
    set_tests_properties(mpi_world_np${ranks} PROPERTIES TIMEOUT 600 LABELS mpi
                         ENVIRONMENT "OMP_NUM_THREADS=1;${DEMMAT_MPI_TEST_ENV}")
  endforeach()
endif()

demmat_skip_missing_laws()
