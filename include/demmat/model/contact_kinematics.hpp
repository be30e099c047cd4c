#pragma once
// What the contact geometry hands to a contact law: everything a law may use about one contact,
// for a particle pair and a particle-wall contact alike (a wall is the partner j with infinite
// radius and mass, so r_eff = R_i and m_eff = m_i there).
#include <cmath>

#include "demmat/core/inline.hpp"
#include "demmat/core/lanes.hpp"
#include "demmat/core/vec3.hpp"

namespace demmat {

struct ContactKinematics {
    Vec3 normal;          // n_ij, unit, pointing from j towards i (eq 3)
    double overlap;       // h_ij > 0 (eq 2)
    double r_eff;         // R_ij = R_i R_j / (R_i + R_j) (eq 19); R_i for a wall
    double m_eff;         // m_ij = m_i m_j / (m_i + m_j) (eq 22); m_i for a wall
    // a = sqrt(R_ij h_ij), the Hertz contact radius: both Hertz's normal force and Mindlin's
    // tangential stiffness scale with it, so the geometry takes the root once per contact
    // (laws that do not read it let the compiler drop it)
    double contact_radius;
    Vec3 velocity;        // v_ij = v_cij - v_cji at the contact point, rotation included (eqs 6-8)
    // for rolling resistance (rolling_resistance.hpp; laws that do not read them let the
    // compiler drop them): w_i - w_j (w_j the wall's at a wall), and the rolling inertia about
    // the contact point, 1 / (1 / (I_i + m_i l_i^2) + 1 / (I_j + m_j l_j^2))
    Vec3 relative_spin;
    double rolling_inertia = 0;
};

// Turns a spring stored in a contact's history (delta_t, the EPSD rolling spring) into the
// current tangent plane with its length kept, before each increment (where the paper is
// silent: eq 16 integrates in a fixed frame, in which a rotating contact's spring would acquire
// a normal part; LAMMPS and LIGGGHTS do the same). Over any number type (core/lanes.hpp): a
// spring with no normal part keeps its bits, signed zeros included, and one that lies along
// the normal keeps only its in-plane remainder.
template <class V3>
DEMMAT_ALWAYS_INLINE void turn_into_tangent_plane(V3& spring, const V3& n) {
    const auto off_plane = dot(spring, n);
    const auto in_plane_already = off_plane == 0.0;
    // one contact skips the rest (its selects then fold away); lanes do not test for it: a
    // branch here made the pair kernel 5 % slower, and few vectors would take it
    if constexpr (std::is_same_v<V3, Vec3>)
        if (in_plane_already) return;
    const auto length2 = norm2(spring);
    const V3 in_plane = spring - off_plane * n;
    const auto in_plane2 = norm2(in_plane);
    spring = select(in_plane_already, spring,
                    select(in_plane2 > 0.0, in_plane * sqrt(length2 / in_plane2), in_plane));
}

}  // namespace demmat
