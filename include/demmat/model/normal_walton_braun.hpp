#pragma once
// Walton and Braun's hysteretic linear normal law (contact.normal = "walton_braun"; O. R. Walton
// and R. L. Braun, J. Rheol. 30 (1986) 949-980; LIGGGHTS's and EDEM's hysteretic spring). Not in
// the paper. A linear spring stiffer in unloading than in loading, so that a contact loses energy
// to plastic deformation rather than to a dashpot:
//   loading, at the largest overlap so far (h >= h_max):  F = k1 h,  and h_max <- h
//   unloading, and reloading below h_max:                 F = k2 (h - h0),  h0 = h_max (1 - k1 / k2),
//                                                         0 while h <= h0 (the dent left behind)
// with k1 = k_loading and k2 = k_unloading >= k1 (N/m, per material; a pair's is the geometric
// mean of its materials', or its own). An impact at any speed takes in k1 h_max^2 / 2 and gives
// back k2 (h_max - h0)^2 / 2 = (k1 / k2) k1 h_max^2 / 2: it rebounds with e = sqrt(k1 / k2), and
// the force falls to zero at the residual overlap h0.
//
// Choices where Walton and Braun are silent, or differ between codes:
//  - h_max is the contact's state (history slot 2, its x, NormalSlot::history_vectors = 1),
//    forgotten when the spheres part (h <= 0): a new contact starts unloaded, the dent of an
//    earlier one is not kept.
//  - Reloading follows the k2 line up to the k1 line, then k1 again (further plastic loading).
//  - The materials' gamma_n adds the paper's dashpot (eq 21) to it; 0 leaves the law alone.
//    A restitution e in the materials, or Tsuji's damping, is refused (takes_restitution): the
//    law's e is sqrt(k1 / k2).
//  - The energy budget does not book the plastic work: the law refuses it (energy_budget).
//  - The time-step rules: half a period on k1 and half on k2, T_c = pi / 2 (sqrt(m / k1) +
//    sqrt(m / k2)); the largest dF/dh is k2.
//  - The rolling spring's k_n (secant_stiffness) is k1, the loading stiffness.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"
#include "demmat/model/slot.hpp"

namespace demmat {

struct WaltonBraunNormal {
    static constexpr const char* name = "walton_braun";
    static constexpr std::array<LawParameter, 2> parameters{{
        {"k_loading", "N/m", "loading stiffness k1", 0.0, std::numeric_limits<double>::infinity(), true,
         std::numeric_limits<double>::quiet_NaN(), true},
        {"k_unloading", "N/m", "unloading stiffness k2 >= k1", 0.0, std::numeric_limits<double>::infinity(), true,
         std::numeric_limits<double>::quiet_NaN(), true},
    }};
    static constexpr std::size_t history_vectors = 1;
    static constexpr bool outlasts_touching = false;
    static constexpr bool takes_restitution = false;
    static constexpr bool energy_budget = false;
    static constexpr const char* energy_budget_reason = "its plastic loss is not booked";

    static double k_loading(const PairParams& p) { return law_value<WaltonBraunNormal, 0>(p); }
    static double k_unloading(const PairParams& p) { return law_value<WaltonBraunNormal, 1>(p); }

    // A material's or a pair's values (k1, k2), where both are given: k2 >= k1, else e > 1.
    static std::string check_values(const double* values) {
        if (values[1] < values[0])
            return "k_unloading must be >= k_loading (the law's restitution is sqrt(k_loading / k_unloading) <= 1)";
        return {};
    }

    // state.x: h_max, the largest overlap of this contact so far
    static NormalContact contact(const PairParams& p, const ContactKinematics& c, Vec3& state) {
        NormalContact out;
        out.touching = c.overlap > 0.0;
        out.load = -1.0;  // the friction cap is |F_n| (eq 24)
        out.contact_radius = c.contact_radius;
        if (!out.touching) return out;
        const double k1 = k_loading(p), k2 = k_unloading(p);
        if (c.overlap >= state.x) {
            state.x = c.overlap;
            out.force = k1 * c.overlap;
        } else {
            const double h0 = state.x * (1.0 - k1 / k2);
            out.force = std::max(k2 * (c.overlap - h0), 0.0);
        }
        return out;
    }
    static double secant_stiffness(const PairParams& p, const ContactKinematics&) { return k_loading(p); }
    // The elastic energy a contact loaded to h gives back on unloading, k1^2 h^2 / (2 k2).
    static double energy(const PairParams& p, double /*r_eff*/, double h) {
        const double k1 = k_loading(p);
        return 0.5 * k1 * k1 / k_unloading(p) * h * h;
    }
    static double collision_time(const PairParams& p, double /*r_eff*/, double m_eff, double /*v*/) {
        return 0.5 * M_PI * (std::sqrt(m_eff / k_loading(p)) + std::sqrt(m_eff / k_unloading(p)));
    }
    static double peak_stiffness(const PairParams& p, double, double, double) { return k_unloading(p); }
};

}  // namespace demmat
