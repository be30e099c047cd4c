#pragma once
// The hand-built contact of the contact law's unit tests (unit/test_contact_law.cpp) and of the
// law choices' validation (validation/test_law_choices.cpp): a tilted contact frame, so that no
// result can come out right by using a fixed axis, with round material values whose forces are
// derived by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "demmat/core/vec3.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace test_support {

// n = (0.6, 0, 0.8), tangents t1 = (0.8, 0, -0.6) and t2 = (0, 1, 0).
inline const demmat::Vec3 kN{0.6, 0.0, 0.8}, kT1{0.8, 0.0, -0.6}, kT2{0.0, 1.0, 0.0};

// E* = 1e6 Pa, G* = 4e5 Pa, gamma_n = 10 1/s, gamma_t = 5 1/s, mu = 0.5.
inline demmat::PairParams hand_params() {
    demmat::PairParams p;
    p.e_eff = 1e6;
    p.g_eff = 4e5;
    p.gamma_n = 10.0;
    p.gamma_t = 5.0;
    p.friction = 0.5;
    return p;
}

// R_ij = 0.01 m, h = 1e-4 m, m_ij = 0.02 kg.
inline demmat::ContactKinematics hand_contact(const demmat::Vec3& velocity) {
    demmat::ContactKinematics c;
    c.normal = kN;
    c.overlap = 1e-4;
    c.r_eff = 0.01;
    c.m_eff = 0.02;
    c.velocity = velocity;
    c.contact_radius = std::sqrt(c.r_eff * c.overlap);
    return c;
}

inline void expect_vec_near(const demmat::Vec3& a, const demmat::Vec3& b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

}  // namespace test_support
