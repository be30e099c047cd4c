#pragma once
// Hooke (linear) normal elastic force, eqs 19-20 with alpha = 1:
//   F = 4/3 E* R_ij h n_ij, i.e. a linear spring of stiffness k_n = 4/3 E* R_ij.
#include <cmath>
#include <limits>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/damping_tsuji.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct HookeNormal {
    static constexpr const char* name = "hooke";
    static constexpr double alpha = 1.0;
    // declared for the registry (slot.hpp, NormalSlot): no state; contacts end at touching; a
    // restitution e gives the exact damping of a linear spring, 2 zeta(e) sqrt(k_n m_ij), in
    // Tsuji's stiffness-scaled form
    static constexpr std::size_t history_vectors = 0;
    static constexpr bool outlasts_touching = false;
    static constexpr bool takes_restitution = true;
    using restitution_damping = TsujiNormalDamping;
    static constexpr auto restitution_rule = LawParameters::Restitution::hooke_scaled;

    static double stiffness(const PairParams& p, double r_eff, double /*h*/ = 0.0) {
        return (4.0 / 3.0) * p.e_eff * r_eff;
    }
    static double secant_stiffness(const PairParams& p, const ContactKinematics& c) { return stiffness(p, c.r_eff); }
    static double force(const PairParams& p, double r_eff, double h) { return stiffness(p, r_eff) * h; }
    static double force(const PairParams& p, const ContactKinematics& c) { return force(p, c.r_eff, c.overlap); }
    static double energy(const PairParams& p, double r_eff, double h) { return 0.5 * stiffness(p, r_eff) * h * h; }
    // The time-step rules (time_step.hpp): the linear spring-dashpot's closed form, T_c =
    // pi / sqrt(w0^2 - (gamma_n / 2)^2) (infinite when overdamped: no rebound), whatever the speed.
    static double collision_time(const PairParams& p, double r_eff, double m_eff, double /*v*/,
                                 bool with_damping = true) {
        const double w0 = std::sqrt(stiffness(p, r_eff) / m_eff);
        const double half_gamma = with_damping ? 0.5 * p.gamma_n : 0.0;
        const double wd2 = w0 * w0 - half_gamma * half_gamma;
        return wd2 > 0 ? M_PI / std::sqrt(wd2) : std::numeric_limits<double>::infinity();
    }
    static double peak_stiffness(const PairParams& p, double r_eff, double /*m_eff*/, double /*v*/) {
        return stiffness(p, r_eff);
    }
};

}  // namespace demmat
