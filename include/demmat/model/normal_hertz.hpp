#pragma once
// Hertz normal elastic force, eqs 19-20 with alpha = 3/2:
//   F = 4/3 E* R_ij^(1/2) h^(3/2) n_ij
#include <cmath>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct HertzNormal {
    static constexpr const char* name = "hertz";
    static constexpr double alpha = 1.5;

    static double force(const PairParams& p, double r_eff, double h) {
        return (4.0 / 3.0) * p.e_eff * std::sqrt(r_eff) * h * std::sqrt(h);
    }
    // the same, from the contact's kinematics: R^(1/2) h^(3/2) = a h with a = sqrt(R h)
    static double force(const PairParams& p, const ContactKinematics& c) {
        return (4.0 / 3.0) * p.e_eff * c.contact_radius * c.overlap;
    }
    // F / h = 4/3 E* a, the secant stiffness (the rolling spring's k_n, rolling_resistance.hpp)
    static double secant_stiffness(const PairParams& p, const ContactKinematics& c) {
        return (4.0 / 3.0) * p.e_eff * c.contact_radius;
    }
    // dF/dh, used by the time-step helpers.
    static double stiffness(const PairParams& p, double r_eff, double h) {
        return 2.0 * p.e_eff * std::sqrt(r_eff * h);
    }
    // Elastic energy stored at overlap h: integral of F dh.
    static double energy(const PairParams& p, double r_eff, double h) {
        return 0.4 * force(p, r_eff, h) * h;
    }
};

}  // namespace demmat
