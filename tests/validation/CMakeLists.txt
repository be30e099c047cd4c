# Validation: against analytic solutions, the paper's Table 2 and published numbers.
demmat_gtest(demmat_validation_tests SOURCES test_paper_validation.cpp test_linear_solution.cpp LABELS validation)

# Friction benchmarks with rigid-body closed forms (incline rolling/sliding, oblique impact).
demmat_gtest(demmat_friction_tests SOURCES test_friction_benchmarks.cpp LABELS validation)

# Integrator orders on a smooth damped contact and one Gear step against eqs 33-41.
demmat_gtest(demmat_integrator_tests SOURCES test_integrator_orders.cpp LABELS validation)

# The contact law's choices beyond the paper (sliding rule, normal force clipping, lever arm,
# tangential stiffness) against closed forms and independent re-implementations.
demmat_gtest(demmat_law_tests SOURCES test_law_choices.cpp test_walton_braun.cpp LABELS validation)

# The golden table of the laws (tests/fixtures/law_golden.csv): every compiled law on a small
# probe, on the scalar loop and the vectorised kernel, one and two threads, against stored
# values. Its two-thread runs are short (200 steps): passive waiting keeps an idle thread from
# spinning against a loaded machine's other work (which made a run up to 50 times slower).
demmat_gtest(demmat_golden_tests SOURCES test_law_golden.cpp LABELS validation ENVIRONMENT "OMP_WAIT_POLICY=passive")

# Rolling resistance and cohesion against closed forms; the energy budget's balance; the
# vectorised pair kernel against the scalar one.
# hwy: test_pair_tile runs the kernel on every instruction set this CPU has (SetSupportedTargetsForTest)
demmat_gtest(demmat_model_tests SOURCES test_rolling_cohesion.cpp test_energy_budget.cpp test_pair_tile.cpp
             LABELS validation LIBS hwy::hwy)

# Post-processing scripts (eq 47 filter against analytic results, plot smoke tests).
add_test(NAME postprocessing COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_postprocessing.py)
set_tests_properties(postprocessing PROPERTIES TIMEOUT 300)

demmat_skip_missing_laws()
