#pragma once
// No tangential force: frictionless contacts (the paper's validation Tests 1-3).
#include "demmat/core/vec3.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct NoTangential {
    static constexpr const char* name = "none";
    static constexpr std::size_t history_vectors = 0;
    static constexpr bool has_history = false;
    static double stiffening_power(const PairParams&, const ContactKinematics&, double, double, double) { return 0.0; }
    static double energy(const PairParams&, const ContactKinematics&, const Vec3&) { return 0.0; }
    static Vec3 force(const PairParams&, const ContactKinematics&, double /*fn_abs*/, const Vec3& /*vt*/,
                      Vec3& /*delta_t*/, double /*dt*/, bool& sliding, Vec3& viscous_out,
                      double& friction_power, double& /*spring_before2*/, bool /*active*/ = true) {
        sliding = false;
        viscous_out = Vec3{};
        friction_power = 0.0;
        return {};
    }
};

}  // namespace demmat
