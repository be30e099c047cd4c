#pragma once
// A contact law assembled from slots (normal elastic, normal damping, tangential), eq 18:
//   F_ij = F_n,ij + F_t,ij
// The composition is a type, chosen once per run (see law_choice.hpp), so the force loop is
// compiled for it and makes no virtual call per contact. The same law serves particle pairs
// and particle-wall contacts.
#include <algorithm>
#include <cmath>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct ContactForce {
    Vec3 force;          // on i from j
    double normal = 0;   // signed normal component (positive = repulsive)
    bool sliding = false;
};

template <class Normal, class Damping, class Tangential>
struct ContactLaw {
    using normal_model = Normal;
    using damping_model = Damping;
    using tangential_model = Tangential;
    static constexpr bool has_history = Tangential::has_history;

    static ContactForce evaluate(const PairParams& p, const ContactKinematics& c, Vec3& delta_t, double dt) {
        const Vec3& n = c.normal;
        const double vn = dot(c.velocity, n);                   // eq 12-14
        const Vec3 vt = c.velocity - vn * n;                     // eq 15
        // eqs 19-22; the floor is -inf for the paper's signed force (the dashpot may pull near
        // separation, and friction is then capped by mu |F_n|) or 0 to clip it (no attraction,
        // cap mu max(F_n, 0)); max(x, -inf) is x exactly, so the default costs no bit
        const double f_elastic = Normal::force(p, c);                              // eqs 19-20
        const double fn = std::max(f_elastic + Damping::force(p, c, f_elastic, vn),  // eqs 21-22
                                   p.normal_force_floor);
        ContactForce out;
        out.normal = fn;
        out.force = fn * n + Tangential::force(p, c, std::abs(fn), vt, delta_t, dt, out.sliding);
        return out;
    }
};

}  // namespace demmat
