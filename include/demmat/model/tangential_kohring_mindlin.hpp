#pragma once
// Tangential spring-dashpot with a Coulomb limit, eqs 16 and 23-27.
//
//   static (25) = elastic (26) + viscous (27):
//     F_s = -k_t delta_t - gamma_t m_ij v_t
//     k_t = 16/3 G* a, a = sqrt(R_ij h_ij)                          (Kohring's form of Mindlin, eq 26)
//   dynamic (24):  |F_d| = mu |F_n|
//   F_t = F_s while |F_s| <= mu |F_n|, else the Sliding rule's force of magnitude mu |F_n| (eq 23)
//
// The two choices the scenario's [contact] table makes here (docs/models.md):
//  - the stiffness, k_t = kt_factor G* a + kt_constant (PairParams, from the run's law choice):
//    16/3 G* a (eq 26, default), 8 G* a (Mindlin, LAMMPS `mindlin`) or a constant k_t (LAMMPS
//    `linear_history`, for Hooke's law). A number, not a type: with 16/3 and 0 the arithmetic
//    is eq 26's to the last bit.
//  - the sliding rule, a type: SlipVelocitySliding (eq 17, the paper, sliding_slip_velocity.hpp)
//    or SpringDirectionSliding (Cundall-Strack / LAMMPS, sliding_spring_direction.hpp).
//
// Choices where the paper is silent:
//  - eq 23 writes the static branch as -t |F_s| too. Read literally it would turn a stuck
//    spring's force along the (noisy, nearly zero) slip velocity; we keep the static force's own
//    direction, as Cundall & Strack and LAMMPS do.
//  - eq 16 integrates v_t in a fixed frame; as the contact rotates that lets delta_t acquire a
//    normal component. Before each increment we project delta_t onto the current tangent plane
//    and restore its length (LAMMPS and LIGGGHTS do the same), then add v_t dt.
//  - the history is the displacement delta_t (eq 16), and the force uses the current k_t(a):
//    as the overlap changes, the spring's force follows k_t at once (LAMMPS `mindlin`; it is
//    what Thornton et al. 2013 call the total form of the force-displacement law).
//  - when the contact slides, the stored spring is limited so that it cannot keep growing
//    beyond the friction limit (each sliding rule says how).
#include <algorithm>
#include <cmath>

#include "demmat/core/inline.hpp"
#include "demmat/core/lanes.hpp"

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"
#include "demmat/model/sliding_slip_velocity.hpp"
#include "demmat/model/sliding_spring_direction.hpp"

namespace demmat {

template <class Sliding>
struct SpringCoulombTangential {
    static constexpr const char* name = "kohring_mindlin";
    static constexpr std::size_t history_vectors = 1;  // delta_t (record slot 0)
    static constexpr bool has_history = true;
    using sliding_rule = Sliding;

    // k_t at contact radius a = sqrt(R h)
    static double stiffness(const PairParams& p, double r_eff, double h) {
        return p.kt_factor * p.g_eff * std::sqrt(r_eff * h) + p.kt_constant;
    }

    // 1/2 k_t |delta_t|^2, for the energy budget (a potential only while k_t is constant:
    // with k_t = k(a) the spring's energy changes with the overlap too, docs/models.md)
    static double energy(const PairParams& p, const ContactKinematics& c, const Vec3& delta_t) {
        return 0.5 * (p.kt_factor * p.g_eff * c.contact_radius + p.kt_constant) * norm2(delta_t);
    }

    // The energy the spring gained over the step from its stiffness changing, not from the
    // motion, as a rate, W: 1/2 |delta_t|^2 (k_t - k_t,old), delta_t the spring before this
    // step's increment (squared norm given), k_t,old at the overlap a step ago, h + v_n dt
    // (dh/dt = -v_n). Mindlin's spring (k_t = f G* a) is not conservative: the energy budget
    // books this apart; a constant k_t has none. A difference, not the rate 1/2 |delta_t|^2
    // dk_t/dt, which is singular where a contact starts (da/dt ~ 1 / a).
    static double stiffening_power(const PairParams& p, const ContactKinematics& c, double vn, double dt,
                                   double before2) {
        if (!(dt > 0.0) || !(before2 > 0.0)) return 0.0;
        const double a_old = std::sqrt(c.r_eff * std::max(c.overlap + vn * dt, 0.0));
        return 0.5 * before2 * p.kt_factor * p.g_eff * (c.contact_radius - a_old) / dt;
    }

    // fn_abs: the load that caps friction. For the energy budget (for double only: the budget is
    // measured by the scalar loop): viscous_out, the dashpot's force of a static contact (its
    // power, viscous . v_t, is what it dissipates; zero while sliding), and friction_power, what
    // sliding takes from the bodies' motion (the work of the force over the step less the energy
    // the spring stores, 1/2 k_t |delta_t|^2 at this k_t), W. Over any number type
    // (core/lanes.hpp: p and c a pair's PairParams and ContactKinematics, or their lanes');
    // `active`: the lanes whose results are kept (lanes past a vector's count do not ask for the
    // sliding branch), true for one contact. For double a contact that sticks returns before
    // the sliding rule; for lanes the rule is computed when any kept lane slides, and each lane
    // keeps its own branch's force and spring.
    template <class P, class K, class T, class V3>
    DEMMAT_ALWAYS_INLINE static V3 force(const P& p, const K& c, const T& fn_abs, const V3& vt, V3& delta_t,
                                         const T& dt, mask_of<T>& sliding, V3& viscous_out, T& friction_power,
                                         T& spring_before2, const mask_of<T>& active = mask_of<T>(true)) {
        turn_into_tangent_plane(delta_t, c.normal);
        delta_t += vt * dt;

        const T kt = p.kt_factor * p.g_eff * c.contact_radius + p.kt_constant;  // stiffness(), a given
        const V3 viscous = p.gamma_t * c.m_eff * vt;
        const V3 f_static = -kt * delta_t - viscous;
        const T f_dynamic = p.friction * fn_abs;
        const mask_of<T> stuck = norm2(f_static) <= f_dynamic * f_dynamic;
        sliding = !stuck;
        if (all_lanes(stuck || !active)) {
            if constexpr (is_scalar<T>) {
                viscous_out = viscous;
                friction_power = 0.0;
            }
            return f_static;
        }
        V3 slid = delta_t;
        const V3 f = Sliding::slide(f_static, viscous, kt, f_dynamic, vt, slid, dt);
        if constexpr (is_scalar<T>) {  // (stuck is false here)
            const double stored_before = norm2(delta_t - vt * dt);  // the spring before this increment
            spring_before2 = stored_before;
            viscous_out = Vec3{};
            friction_power = dt > 0.0 ? -dot(f, vt) - 0.5 * kt * (norm2(slid) - stored_before) / dt : 0.0;
        }
        delta_t = select(stuck, delta_t, slid);
        return select(stuck, f_static, f);
    }
};

// The paper's tangential law (eqs 16-17, 23-27).
using KohringMindlinTangential = SpringCoulombTangential<SlipVelocitySliding>;

}  // namespace demmat
