#pragma once
// Sliding rule of the paper (the default, contact.sliding = "slip_velocity"), eqs 17 and 24:
// once the static force exceeds the Coulomb limit, friction is mu |F_n| against the current
// slip velocity,
//   F_t = -mu |F_n| t_ij,  t_ij = v_t / |v_t| if v_t != 0, else delta_t / |delta_t| (eq 17).
// Choices where the paper is silent:
//  - eq 17 says "v_t if v_t != 0"; we treat v_t as zero when the slip of this step, |v_t| dt,
//    is below 1e-9 of the stored |delta_t|, so round-off in a nearly stuck contact cannot pick
//    the direction.
//  - the stored spring is limited to the Coulomb force along the same direction,
//    delta_t = mu |F_n| / k_t t_ij, so that it cannot keep growing beyond the friction limit and
//    the contact sticks again at once when the slip reverses. The spring so turns with the slip
//    velocity: a loaded spring whose slip reverses while sliding loses its elastic recoil (the
//    difference from the spring-direction rule, sliding_spring_direction.hpp).
#include <cmath>

#include "demmat/core/inline.hpp"
#include "demmat/core/lanes.hpp"
#include "demmat/core/vec3.hpp"

namespace demmat {

struct SlipVelocitySliding {
    static constexpr const char* name = "slip_velocity";

    // f_static: the trial force -k_t delta_t - viscous; viscous = gamma_t m_ij v_t; limit = mu |F_n|.
    // Returns the sliding force and resets delta_t. Over any number type (core/lanes.hpp).
    template <class V3, class T>
    DEMMAT_ALWAYS_INLINE static V3 slide(const V3& /*f_static*/, const V3& /*viscous*/, const T& kt, const T& limit,
                                         const V3& vt, V3& delta_t, const T& dt) {
        const T slip = norm(vt), stored = norm(delta_t);
        // eq 17's direction: v_t / |v_t|, else delta_t / |delta_t|, else none (one division of
        // the chosen vector by its length)
        const auto along_slip = slip > 0.0 && slip * dt > 1e-9 * stored;
        const auto along_spring = !along_slip && stored > 0.0;
        const V3 t = select(along_slip || along_spring,
                            select(along_slip, vt, delta_t) / select(along_slip, slip, stored), V3{});
        delta_t = select(kt > 0.0, (limit / kt) * t, V3{});
        return -limit * t;
    }
};

}  // namespace demmat
