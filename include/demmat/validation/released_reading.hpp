#pragma once
// A second reading of the paper's Tests 1-3 (Table 2), beside paper_tests.hpp's: the moving
// sphere is released from a distance, so that the contact starts off the time grid, and hits a
// free sphere under Hertz's law; eq 43 is the RMS of the moving sphere's z over every step from
// the release to contact + 2 T_c. The paper says "Hertz" for its model and is silent on the
// start; with this reading Test 1 comes within ~20 % of Table 2 for all three schemes
// (docs/validation.md), where the on-grid Hooke reading of paper_tests.hpp is 7x off for Gear.
//
// Choices where the paper is silent:
//  - release: the moving sphere starts 0.08 m (kGap) above contact at v0 = 1 m/s, both spheres
//    free, equal (Table 1), the partner at rest; contact at t = 0.08 s, not a multiple of dt;
//  - T_c: the undamped Hertz collision time of the pair at v0 (table1_collision_time), dt = T_c / N;
//  - Test 3: gravity on both spheres, so the relative motion is Test 2's and z falls besides;
//  - the reference: the relative motion integrated by classical Runge-Kutta at T_c / 20000
//    through the contact (free flight is exact), checked in tests/validation/test_paper_validation.cpp
//    against the energy and the closed-form T_c of the undamped Hertz impact.
#include <vector>

#include "demmat/integrate/integrator.hpp"

namespace demmat::validation {

inline constexpr double kReleaseGap = 0.08;  // m

struct ReleasedResult {
    double dt = 0, collision_time = 0;
    double error = 0;  // eq 43, RMS of z over every step from the release, m
    std::vector<double> time, z_method, z_reference;
};

// test 1, 2 or 3; dt = T_c / steps_per_collision
ReleasedResult run_released_test(int test, IntegratorKind scheme, double steps_per_collision);

// The reference trajectory's z of the moving sphere at time t (same test), for plots and tests.
class ReleasedReference {
public:
    explicit ReleasedReference(int test);
    double z(double t) const;
    double contact_start() const { return t_contact_; }
    double contact_end() const { return t_separation_; }
    double rebound_speed() const { return v_after_; }  // relative, after the contact

private:
    int test_;
    double t_contact_ = 0, t_separation_ = 0, v_after_ = 0, h_step_ = 0;
    std::vector<double> gap_;  // centre distance minus 2R over the contact, every h_step_
};

}  // namespace demmat::validation
