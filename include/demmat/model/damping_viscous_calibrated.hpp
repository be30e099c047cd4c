#pragma once
// The paper's viscous normal damping (eqs 21-22, F = -gamma_n m_ij v_n with a gamma_n constant
// through the impact) for Hertz's law, with gamma_n calibrated so that a head-on impact at the
// calibration speed v_c rebounds with the pair's restitution e (docs/models.md, "Restitution
// input"). The Hertz-dashpot impact is self-similar: with K = 4/3 E* sqrt(R_ij) its restitution
// depends only on g = gamma_n T, T = (m_ij / (K v^(1/2)))^(2/5) (restitution.hpp), so
//   gamma_n = g (K / m_ij)^(2/5) v_c^(1/5)
// gives e at v_c for every pair of particles, whatever their radii and masses; the number
// PairParams::damping_alpha holds g v_c^(1/5) (material.cpp). At other speeds e differs (higher
// at faster impacts), as it does for the paper's model; contact.damping = "tsuji" is the form
// in which it does not. K is read from the pair's current E*, so a stiffness ramp keeps e.
#include <cmath>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct CalibratedViscousDamping {
    static constexpr const char* name = "viscous (calibrated)";
    static double force(const PairParams& p, const ContactKinematics& c, double /*f_elastic*/, double vn) {
        const double k = (4.0 / 3.0) * p.e_eff * std::sqrt(c.r_eff);
        const double gamma_n = p.damping_alpha * std::pow(k / c.m_eff, 0.4);
        return -gamma_n * c.m_eff * vn;
    }
};

}  // namespace demmat
