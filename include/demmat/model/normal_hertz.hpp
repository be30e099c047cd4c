#pragma once
// Hertz normal elastic force, eqs 19-20 with alpha = 3/2:
//   F = 4/3 E* R_ij^(1/2) h^(3/2) n_ij
#include <cmath>

#include "demmat/core/inline.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/damping_viscous_calibrated.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct HertzNormal {
    static constexpr const char* name = "hertz";
    static constexpr double alpha = 1.5;
    // declared for the registry (slot.hpp, NormalSlot): no state; contacts end at touching; a
    // restitution e calibrates the paper's constant gamma_n per contact
    static constexpr std::size_t history_vectors = 0;
    static constexpr bool outlasts_touching = false;
    static constexpr bool takes_restitution = true;
    using restitution_damping = CalibratedViscousDamping;
    static constexpr auto restitution_rule = LawParameters::Restitution::hertz_viscous;

    static double force(const PairParams& p, double r_eff, double h) {
        return (4.0 / 3.0) * p.e_eff * std::sqrt(r_eff) * h * std::sqrt(h);
    }
    // the same, from the contact's kinematics: R^(1/2) h^(3/2) = a h with a = sqrt(R h); over any
    // number type (core/lanes.hpp: p and c a pair's PairParams and ContactKinematics, or their
    // lanes')
    template <class P, class K>
    DEMMAT_ALWAYS_INLINE static auto force(const P& p, const K& c) {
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
    // The time-step rules (time_step.hpp), Hertz theory of an undamped head-on impact at speed
    // v: h_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), T_c = c h_max / v with
    // c = 2 Gamma(7/5) Gamma(1/2) / Gamma(9/10) = 2.9432, and the stiffness dF/dh at h_max.
    static double max_overlap(const PairParams& p, double r_eff, double m_eff, double v) {
        const double k = (4.0 / 3.0) * p.e_eff * std::sqrt(r_eff);  // F = k h^(3/2)
        return std::pow(5.0 * m_eff * v * v / (4.0 * k), 0.4);
    }
    static double collision_time(const PairParams& p, double r_eff, double m_eff, double v) {
        static const double c = 2.0 * std::tgamma(1.4) * std::tgamma(0.5) / std::tgamma(0.9);
        return c * max_overlap(p, r_eff, m_eff, v) / v;
    }
    static double peak_stiffness(const PairParams& p, double r_eff, double m_eff, double v) {
        return stiffness(p, r_eff, max_overlap(p, r_eff, m_eff, v));
    }
};

}  // namespace demmat
