#pragma once
// Sliding rule of Cundall & Strack as LAMMPS (pair granular, tangential `linear_history` and
// `mindlin`, src/GRANULAR/gran_sub_mod_tangential.cpp) and LIGGGHTS apply it
// (contact.sliding = "spring_direction"): once the trial force F_s = -k_t delta_t - gamma_t
// m_ij v_t exceeds the Coulomb limit, it is scaled back to the limit along its own direction,
//   F_t = mu |F_n| F_s / |F_s|,
// and the spring is reset to the elastic part of that force, the viscous part included in it:
//   -k_t delta_t - gamma_t m_ij v_t = F_t,  i.e.  delta_t = -(F_t + gamma_t m_ij v_t) / k_t.
// A loaded spring so keeps its direction while the contact slides and pushes back when the
// slip reverses (its elastic recoil), where the paper's rule (sliding_slip_velocity.hpp)
// turns it to the slip velocity at once. The paper's eq 17 is not used.
// Where we differ from LAMMPS: it sets F_t = 0 when the stored spring is empty; after the
// increment delta_t += v_t dt that happens only for v_t = 0 (no trial force to scale) or in
// an evaluation with dt = 0 (our initial-state and output evaluations), where we scale the
// viscous trial force like any other, so that those evaluations give the first step's force.
// With k_t = 0 (no shear modulus) the spring stays empty.
#include "demmat/core/inline.hpp"
#include "demmat/core/lanes.hpp"
#include "demmat/core/vec3.hpp"

namespace demmat {

struct SpringDirectionSliding {
    static constexpr const char* name = "spring_direction";

    // Over any number type (core/lanes.hpp).
    template <class V3, class T>
    DEMMAT_ALWAYS_INLINE static V3 slide(const V3& f_static, const V3& viscous, const T& kt, const T& limit,
                                         const V3& /*vt*/, V3& delta_t, const T& /*dt*/) {
        const V3 f = (limit / norm(f_static)) * f_static;  // |f_static| > limit >= 0 here
        delta_t = select(kt > 0.0, (-1.0 / kt) * (f + viscous), V3{});
        return f;
    }
};

}  // namespace demmat
