#pragma once
// Normal damping scaled with the contact's stiffness (Tsuji, Tanaka & Ishida 1992; the form of
// LAMMPS `pair granular ... damping tsuji`, src/GRANULAR/gran_sub_mod_damping.cpp,
// GranSubModDampingTsuji, and of LIGGGHTS's default Hertz model):
//   F_d = -alpha sqrt(m_ij F_e / h) v_n,
// F_e the elastic normal force (eq 20) and h the overlap, so F_e / h is the contact's secant
// stiffness: 4/3 E* R_ij = k_n for Hooke, 4/3 E* sqrt(R_ij) h^(1/2) for Hertz. For Hertz that is
// Tsuji's eta = alpha sqrt(m K) h^(1/4) (K = 4/3 E* sqrt(R_ij)), with which the restitution
// coefficient does not depend on the impact speed; alpha(e) is the per-pair number
// PairParams::damping_alpha (restitution.hpp: tsuji_alpha for contact.damping = "tsuji", or
// 2 zeta(e) for Hooke's law with a restitution given, where this force is the paper's
// -gamma_n m_ij v_n with gamma_n = 2 zeta sqrt(k_n / m_ij) set for each contact, so that every
// particle pair, whatever its radii and masses, rebounds with e).
// The max(0, ...) and the h > 0 guard are LAMMPS's (gran_damping_tsuji_prefactor).
#include "demmat/core/inline.hpp"
#include "demmat/core/lanes.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct TsujiNormalDamping {
    static constexpr const char* name = "tsuji";
    // f_elastic: the elastic normal force of this contact; vn = v_ij . n_ij (negative while
    // approaching). Returns the signed force component along n_ij. Over any number type
    // (core/lanes.hpp: p and c a pair's PairParams and ContactKinematics, or their lanes');
    // max(0, x) is std::max's rule, 0 < x ? x : 0.
    template <class P, class K, class T>
    DEMMAT_ALWAYS_INLINE static T force(const P& p, const K& c, const T& f_elastic, const T& vn) {
        const T ratio = c.m_eff * f_elastic / c.overlap;
        const T secant = select(c.overlap > 0.0, select(0.0 < ratio, ratio, T(0.0)), T(0.0));
        return -p.damping_alpha * sqrt(secant) * vn;
    }
};

}  // namespace demmat
