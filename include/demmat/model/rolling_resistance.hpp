#pragma once
// Rolling resistance (contact.rolling, docs/models.md "Rolling resistance"): a torque that
// resists the relative rolling of two bodies in contact, with the pair's coefficient of rolling
// friction mu_r (dimensionless; PairParams::rolling_friction). Not in the paper.
//
// Relative rolling: w_r, the part of w_i - w_j in the contact's tangent plane (twist about n is
// not resisted), w_j the wall's angular velocity at a wall. The torque M_r acts on i and -M_r
// on j (a couple: the contact force, and so Newton's third law and momentum, are untouched).
// Its limit is M_m = mu_r R_ij L, L the load that caps friction (|F_n|, or max(F_n, 0) with
// a clipped force, or a cohesive law's |F_ne + 2 F_po|), R_ij the rolling radius (R_i at a wall).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

// contact.rolling = "none" (the paper): no torque beyond that of the contact force (eq 32).
struct NoRolling {
    static constexpr const char* name = "none";
    static constexpr bool has_torque = false;
    static constexpr std::size_t history_vectors = 0;
    static constexpr bool has_history = false;
    static Vec3 torque(const PairParams&, const ContactKinematics&, double, double, Vec3&, double, double& power,
                       double&) {
        power = 0;
        return {};
    }
};

// Relative rolling velocity w_r (tangent-plane part of w_i - w_j).
inline Vec3 rolling_velocity(const ContactKinematics& c) {
    return c.relative_spin - dot(c.relative_spin, c.normal) * c.normal;
}

// contact.rolling = "constant": the constant directional torque (CDT; Zhou et al. 1999, model A
// of Ai et al. 2011, LIGGGHTS `rolling_friction cdt`),
//   M_r = -mu_r R_ij L w_r / |w_r|.
// A sphere rolling on a plane decelerates at 5/7 mu_r g (R - h/2 ~ R). The torque does not
// vanish as w_r does, so a sphere that has come to rest is kicked back and forth by one step's
// torque (|dw| = mu_r R L dt / I) about zero: it rests to within that jitter, not exactly; the
// spring model below rests exactly.
struct ConstantTorqueRolling {
    static constexpr const char* name = "constant";
    static constexpr bool has_torque = true;
    static constexpr std::size_t history_vectors = 0;
    static constexpr bool has_history = false;
    static Vec3 torque(const PairParams& p, const ContactKinematics& c, double load, double /*k_n*/, Vec3& /*spring*/,
                       double /*dt*/, double& power, double& /*spring_before2*/) {
        const Vec3 wr = rolling_velocity(c);
        const double speed = norm(wr);
        if (!(speed > 0.0)) {
            power = 0;
            return {};
        }
        const double limit = p.rolling_friction * c.r_eff * load;
        power = limit * speed;  // -M_r . w_r
        return (-limit / speed) * wr;
    }
};

// contact.rolling = "epsd": the elastic-plastic spring-dashpot model (model C of Ai, Chen,
// Rotter & Ooi 2011, Powder Technol. 206: 269-282; LIGGGHTS `epsd`), with its own history (the
// spring torque M_k, history slot 1):
//   k_r = 2.25 k_n mu_r^2 R_ij^2        (k_n = 4/3 E* a, the normal secant stiffness; Hooke: 4/3 E* R_ij)
//   M_k <- M_k - k_r w_r dt,  |M_k| <= M_m = mu_r R_ij L  (beyond: scaled back to M_m, "plastic")
//   M_d = -eta_r 2 sqrt(I_r k_r) w_r while |M_k| < M_m, else 0 (Ai's f = 0)
//   M_r = M_k + M_d, |M_r| <= M_m (M_d shortened to keep it so: our choice, see below),
// I_r = 1 / (1 / (I_i + m_i l_i^2) + 1 / (I_j + m_j l_j^2)) about the contact point (l the lever
// arm; the wall's term is absent), eta_r the pair's rolling damping ratio (PairParams::
// rolling_damping, Ai et al. suggest 0.3). As delta_t (tangential_kohring_mindlin.hpp), M_k is
// turned into the current tangent plane with its length kept before each increment.
struct EpsdRolling {
    static constexpr const char* name = "epsd";
    static constexpr bool has_torque = true;
    static constexpr std::size_t history_vectors = 1;  // the spring torque M_k (record slot 1)
    static constexpr bool has_history = true;
    // Its own time-step rule (a slot's time_step_warning, sim/time_step.hpp): at mu_r >= 0.3 the
    // rolling spring and dashpot, explicit, act on the spheres' own inertia from every contact
    // and need dt <= T_c / 40 (docs/pile_study.md: at T_c / 20 a pile never came to rest).
    // Empty when dt is fine.
    static std::string general(double x, int digits) {  // printf's %.*g
        char text[40];
        std::snprintf(text, sizeof text, "%.*g", digits, x);
        return text;
    }
    static std::string time_step_warning(const MaterialTable& materials, double dt, double collision_time) {
        if (!(dt > collision_time / 40.0)) return {};
        double mu_r = 0;
        for (int m = 0; m < materials.size(); ++m)
            for (int n = 0; n < materials.size(); ++n) mu_r = std::max(mu_r, materials.pair(m, n).rolling_friction);
        if (mu_r < 0.3) return {};
        return "contact.rolling = \"epsd\" with mu_r = " + general(mu_r, 6) + " needs dt <= T_c/40 = " +
               general(collision_time / 40.0, 4) +
               " s (its spring and dashpot, explicit, act on the spheres' own inertia from every contact; at T_c/20 a "
               "pile never came to rest); dt = " +
               general(dt, 4) + " s";
    }
    // spring_before2: |M_k|^2 before this step's increment, for the energy budget
    static Vec3 torque(const PairParams& p, const ContactKinematics& c, double load, double k_n, Vec3& spring,
                       double dt, double& power, double& spring_before2) {
        turn_into_tangent_plane(spring, c.normal);
        const Vec3 wr = rolling_velocity(c);
        const double kr = 2.25 * k_n * p.rolling_friction * p.rolling_friction * c.r_eff * c.r_eff;
        const Vec3 before = spring;
        spring_before2 = norm2(before);
        spring -= (kr * dt) * wr;
        const double limit = p.rolling_friction * c.r_eff * load;
        const double m2 = norm2(spring);
        if (m2 > limit * limit) {
            spring *= limit / std::sqrt(m2);
            // the work of the torque over the step less what the spring stored (its plastic slip)
            power = kr > 0.0 && dt > 0.0 ? -dot(spring, wr) - 0.5 * (norm2(spring) - norm2(before)) / (kr * dt) : 0.0;
            return spring;
        }
        Vec3 damping = (-p.rolling_damping * 2.0 * std::sqrt(c.rolling_inertia * kr)) * wr;
        // the whole torque within M_m too (where Ai et al. are silent): a spring just below its
        // limit, as a load that grows for a step leaves it, would otherwise add the dashpot's
        // torque, many times M_m in a rolling contact, and brake the sphere beyond the limit
        const double total2 = norm2(spring + damping);
        if (total2 > limit * limit) damping = (limit / std::sqrt(total2)) * (spring + damping) - spring;
        power = -dot(damping, wr);
        return spring + damping;
    }
    // The energy the spring gained over the step from k_r changing (k_r follows k_n), not from
    // the motion, as a rate, W: 1/2 |M_k|^2 (1 / k_r - 1 / k_r,old), M_k before this step's
    // increment (squared norm given), k_n and k_n,old now and a step ago.
    static double stiffening_power(const PairParams& p, const ContactKinematics& c, double k_n, double k_n_old,
                                   double dt, double before2) {
        const double scale = 2.25 * p.rolling_friction * p.rolling_friction * c.r_eff * c.r_eff;
        if (!(dt > 0.0) || !(before2 > 0.0) || !(k_n * scale > 0.0) || !(k_n_old * scale > 0.0)) return 0.0;
        return 0.5 * before2 * (1.0 / (k_n * scale) - 1.0 / (k_n_old * scale)) / dt;
    }
    // the energy the spring holds, 1/2 |M_k|^2 / k_r
    static double energy(const PairParams& p, const ContactKinematics& c, double k_n, const Vec3& spring) {
        const double kr = 2.25 * k_n * p.rolling_friction * p.rolling_friction * c.r_eff * c.r_eff;
        return kr > 0.0 ? 0.5 * norm2(spring) / kr : 0.0;
    }
};

}  // namespace demmat
