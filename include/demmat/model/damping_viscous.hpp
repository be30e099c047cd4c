#pragma once
// Normal viscous damping, eqs 21-22:  F = -gamma_n m_ij v_n,ij.
// The paper applies it whatever the overlap, so the total normal force can turn slightly
// attractive just before separation; by default we keep that (it is what the closed-form linear
// spring-dashpot solution assumes). contact.normal_force = "clipped" clips the total at zero
// (ContactLaw, contact_law.hpp: PairParams::normal_force_floor), as LAMMPS's limit_damping does.
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

struct ViscousNormalDamping {
    static constexpr const char* name = "viscous";
    // vn: normal relative velocity, v_ij . n_ij (negative while approaching). Returns the signed
    // force component along n_ij.
    static double force(const PairParams& p, double m_eff, double vn) { return -p.gamma_n * m_eff * vn; }
    // the slot's interface (ContactLaw): the elastic force is not needed here
    static double force(const PairParams& p, const ContactKinematics& c, double /*f_elastic*/, double vn) {
        return force(p, c.m_eff, vn);
    }
};

}  // namespace demmat
