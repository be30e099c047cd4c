#pragma once
// Tangential force with Coulomb limit, eqs 16-17 and 23-27.
//
//   static (25) = elastic (26) + viscous (27):
//     F_s = -16/3 G* sqrt(R_ij h_ij) delta_t - gamma_t m_ij v_t        (Kohring's form of Mindlin)
//   dynamic (24):  |F_d| = mu |F_n|
//   F_t = F_s while |F_s| <= mu |F_n|, else -mu |F_n| t_ij            (min rule, eq 23)
//
// Choices where the paper is silent:
//  - eq 23 writes the static branch as -t |F_s| too. Read literally it would turn a stuck
//    spring's force along the (noisy, nearly zero) slip velocity; we keep the static force's own
//    direction, as Cundall & Strack and LAMMPS do. The direction rule t_ij of eq 17 is used in
//    the sliding branch, where it makes friction oppose slip. eq 17 says "v_t if v_t != 0";
//    we treat v_t as zero when the slip of this step, |v_t| dt, is below 1e-9 of the stored
//    |delta_t|, so round-off in a nearly stuck contact cannot pick the direction.
//  - eq 16 integrates v_t in a fixed frame; as the contact rotates that lets delta_t acquire a
//    normal component. Before each increment we project delta_t onto the current tangent plane
//    and restore its length (LAMMPS and LIGGGHTS do the same), then add v_t dt.
//  - when the contact slides, the stored spring is limited to the Coulomb force:
//    delta_t = mu |F_n| / k_t * t_ij, so that it cannot keep growing beyond the friction limit
//    and the contact sticks again at once when the slip reverses.
#include <cmath>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct KohringMindlinTangential {
    static constexpr const char* name = "kohring_mindlin";
    static constexpr bool has_history = true;

    static double stiffness(const PairParams& p, double r_eff, double h) {
        return (16.0 / 3.0) * p.g_eff * std::sqrt(r_eff * h);
    }

    static Vec3 force(const PairParams& p, const ContactKinematics& c, double fn_abs, const Vec3& vt,
                      Vec3& delta_t, double dt, bool& sliding) {
        const Vec3& n = c.normal;
        const double off_plane = dot(delta_t, n);
        if (off_plane != 0.0) {
            const double length2 = norm2(delta_t);
            delta_t -= off_plane * n;
            const double in_plane2 = norm2(delta_t);
            if (in_plane2 > 0.0) delta_t *= std::sqrt(length2 / in_plane2);
        }
        delta_t += vt * dt;

        const double kt = (16.0 / 3.0) * p.g_eff * c.contact_radius;  // stiffness(), a = sqrt(R h) given
        const Vec3 f_static = -kt * delta_t - p.gamma_t * c.m_eff * vt;
        const double f_dynamic = p.friction * fn_abs;
        if (norm2(f_static) <= f_dynamic * f_dynamic) {
            sliding = false;
            return f_static;
        }
        sliding = true;
        const double slip = norm(vt), stored = norm(delta_t);
        Vec3 t;  // eq 17
        if (slip > 0.0 && slip * dt > 1e-9 * stored) t = vt / slip;
        else if (stored > 0.0) t = delta_t / stored;
        delta_t = kt > 0.0 ? (f_dynamic / kt) * t : Vec3{};
        return -f_dynamic * t;
    }
};

}  // namespace demmat
