#pragma once
// Normal viscous damping, eqs 21-22:  F = -gamma_n m_ij v_n,ij.
// The paper applies it whatever the overlap, so the total normal force can turn slightly
// attractive just before separation; by default we keep that (it is what the closed-form linear
// spring-dashpot solution assumes). contact.normal_force = "clipped" clips the total at zero
// (ContactLaw, contact_law.hpp: PairParams::normal_force_floor), as LAMMPS's limit_damping does.
#include "demmat/core/inline.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct ViscousNormalDamping {
    static constexpr const char* name = "viscous";
    // vn: normal relative velocity, v_ij . n_ij (negative while approaching). Returns the signed
    // force component along n_ij. Over any number type (core/lanes.hpp): p and c are a pair's
    // PairParams and ContactKinematics, or their lanes'. The elastic force is not needed here.
    template <class P, class K, class T>
    DEMMAT_ALWAYS_INLINE static T force(const P& p, const K& c, const T& /*f_elastic*/, const T& vn) {
        return -p.gamma_n * c.m_eff * vn;
    }
};

}  // namespace demmat
