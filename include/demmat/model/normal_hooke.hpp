#pragma once
// Hooke (linear) normal elastic force, eqs 19-20 with alpha = 1:
//   F = 4/3 E* R_ij h n_ij, i.e. a linear spring of stiffness k_n = 4/3 E* R_ij.
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct HookeNormal {
    static constexpr const char* name = "hooke";
    static constexpr double alpha = 1.0;

    static double stiffness(const PairParams& p, double r_eff, double /*h*/ = 0.0) {
        return (4.0 / 3.0) * p.e_eff * r_eff;
    }
    static double secant_stiffness(const PairParams& p, const ContactKinematics& c) { return stiffness(p, c.r_eff); }
    static double force(const PairParams& p, double r_eff, double h) { return stiffness(p, r_eff) * h; }
    static double force(const PairParams& p, const ContactKinematics& c) { return force(p, c.r_eff, c.overlap); }
    static double energy(const PairParams& p, double r_eff, double h) { return 0.5 * stiffness(p, r_eff) * h * h; }
};

}  // namespace demmat
