#pragma once
// Cohesive normal laws on Hertz's elastic contact (contact.cohesion, docs/models.md
// "Cohesion"): DMT and JKR, with the pair's surface energy gamma (J/m^2; PairParams::
// surface_energy). The work of adhesion of two like surfaces is w = 2 gamma (Dupre), so the
// pull-off force 3/2 pi w R_ij reads 3 pi gamma R_ij; gamma is LAMMPS's `cohesion` of its
// `jkr` and `dmt` normal models. Both laws reduce to Hertz (eq 20) at gamma = 0.
//
// What a cohesive law gives the composed law (ContactLaw, contact_law.hpp):
//   touching      whether the contact exists (JKR's outlasts touching, see below)
//   force         the elastic-adhesive normal force F_ne (positive = repulsive)
//   load          the load that caps friction and rolling resistance, |F_ne + 2 F_po|, F_po
//                 the law's pull-off force: the friction limit of Thornton & Yin (1991) as
//                 LAMMPS's granular models use it, so that an adhesive contact at zero net
//                 load still has friction (mu 2 F_po at F_ne = 0... 0 at F_ne = -2 F_po)
//   contact_radius the contact radius a, read by the tangential stiffness k_t (eq 26 with a)
#include <algorithm>
#include <cmath>

#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"
#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/slot.hpp"

namespace demmat {

// DMT (Derjaguin, Muller & Toporov 1975): Hertz plus a constant attraction while the spheres
// overlap,
//   F_ne = 4/3 E* R_ij^(1/2) h^(3/2) - 2 pi w R_ij = Hertz - 4 pi gamma R_ij,  h > 0;
// the contact starts and ends at h = 0 (F_po = 4 pi gamma R_ij, the force that parts them).
// Conservative: U = U_Hertz - 4 pi gamma R_ij h, zero at touching.
struct DmtNormal {
    static constexpr const char* name = "dmt";
    static constexpr double alpha = 1.5;
    // declared for the registry (slot.hpp, NormalSlot): no state; contacts end at touching; the
    // materials' gamma_n damps it (a restitution assumes a contact without adhesion); Hertz's T_c
    static constexpr std::size_t history_vectors = 0;
    static constexpr bool outlasts_touching = false;
    static constexpr bool takes_restitution = false;
    static double collision_time(const PairParams& p, double r_eff, double m_eff, double v) {
        return HertzNormal::collision_time(p, r_eff, m_eff, v);
    }
    static double peak_stiffness(const PairParams& p, double r_eff, double m_eff, double v) {
        return HertzNormal::peak_stiffness(p, r_eff, m_eff, v);
    }

    static double pulloff_force(const PairParams& p, double r_eff) { return 4.0 * M_PI * p.surface_energy * r_eff; }
    static double pulloff_separation(const PairParams&, double) { return 0.0; }
    static NormalContact contact(const PairParams& p, const ContactKinematics& c, Vec3& /*state*/) {
        NormalContact out;
        out.touching = c.overlap > 0.0;
        const double f_po = pulloff_force(p, c.r_eff);
        out.force = HertzNormal::force(p, c) - f_po;
        out.load = std::abs(out.force + 2.0 * f_po);
        out.contact_radius = c.contact_radius;
        return out;
    }
    static double stiffness(const PairParams& p, double r_eff, double h) { return HertzNormal::stiffness(p, r_eff, h); }
    static double secant_stiffness(const PairParams& p, const ContactKinematics& c) {
        return (4.0 / 3.0) * p.e_eff * c.contact_radius;
    }
    static double energy(const PairParams& p, double r_eff, double h) {
        return HertzNormal::energy(p, r_eff, h) - pulloff_force(p, r_eff) * h;
    }
};

// JKR (Johnson, Kendall & Roberts 1971), in the contact radius a (Johnson 1985, ch. 5):
//   h(a)    = a^2 / R - sqrt(2 pi w a / E*)
//   F_ne(a) = 4 E* a^3 / (3 R) - sqrt(8 pi w E* a^3),     R = R_ij, w = 2 gamma.
// Hysteresis: approaching spheres touch at h = 0 and snap onto the curve (a jumps to
// (2 pi w R^2 / E*)^(1/3), F_ne to -4/3 pi w R); parting, the contact follows the curve past
// the tensile maximum -3/2 pi w R (the pull-off force, at a = a0 / 4^(1/3), a0 the radius at
// zero load) down to the separation where dh/da = 0,
//   h_c = -3/4 (pi^2 w^2 R / E*^2)^(1/3),  a_c = a0 / 6^(2/3),  F_ne = -5/6 pi w R,
// beyond which no equilibrium exists and the contact breaks (under displacement control; LAMMPS
// breaks at the tensile maximum instead, a0 / 4^(1/3): there the two differ). The state vector
// (history slot 2) holds x = 1 while the contact exists, so a contact stretched to
// h_c < h <= 0 persists and a new one does not form before h > 0; the neighbour lists reach
// |h_c| beyond touching (World: NeighborSearch::set_contact_reach).
// a(h) is the largest root of x^4 / R - c x - h = 0 in x = sqrt(a), c = sqrt(2 pi w / E*):
// Newton from x0 = (R max(h, 0))^(1/4) + (c R)^(1/3), where the quartic is positive (so on the
// convex side to the right of the root, from which Newton descends monotonically).
struct JkrNormal {
    static constexpr const char* name = "jkr";
    static constexpr double alpha = 1.5;
    // declared for the registry (slot.hpp, NormalSlot): one state vector (bonded or not);
    // contacts outlast touching, to pulloff_separation; the materials' gamma_n damps it; Hertz's T_c
    static constexpr std::size_t history_vectors = 1;
    static constexpr bool outlasts_touching = true;
    static constexpr bool takes_restitution = false;
    static double collision_time(const PairParams& p, double r_eff, double m_eff, double v) {
        return HertzNormal::collision_time(p, r_eff, m_eff, v);
    }
    static double peak_stiffness(const PairParams& p, double r_eff, double m_eff, double v) {
        return HertzNormal::peak_stiffness(p, r_eff, m_eff, v);
    }

    static double work_of_adhesion(const PairParams& p) { return 2.0 * p.surface_energy; }
    static double pulloff_force(const PairParams& p, double r_eff) { return 3.0 * M_PI * p.surface_energy * r_eff; }
    // |h_c| >= 0
    static double pulloff_separation(const PairParams& p, double r_eff) {
        const double w = work_of_adhesion(p);
        return 0.75 * std::cbrt(M_PI * M_PI * w * w * r_eff / (p.e_eff * p.e_eff));
    }
    static double contact_radius(const PairParams& p, double r_eff, double h) {
        const double c = std::sqrt(2.0 * M_PI * work_of_adhesion(p) / p.e_eff);
        double x = std::sqrt(std::sqrt(r_eff * std::max(h, 0.0))) + std::cbrt(c * r_eff);
        for (int k = 0; k < 60; ++k) {
            const double x3 = x * x * x;
            const double f = x3 * x / r_eff - c * x - h, slope = 4.0 * x3 / r_eff - c;
            if (!(slope > 0.0) || !(f > 0.0)) break;  // at the root (f <= 0 by round-off), or at h_c
            const double step = f / slope;
            x -= step;
            if (step <= 1e-15 * x) break;
        }
        return x * x;
    }
    static double force_at(const PairParams& p, double r_eff, double a) {
        return 4.0 * p.e_eff * a * a * a / (3.0 * r_eff) -
               std::sqrt(8.0 * M_PI * work_of_adhesion(p) * p.e_eff * a * a * a);
    }
    static NormalContact contact(const PairParams& p, const ContactKinematics& c, Vec3& state) {
        NormalContact out;
        const bool bonded = state.x != 0.0;
        out.touching = bonded ? c.overlap > -pulloff_separation(p, c.r_eff) : c.overlap > 0.0;
        if (!out.touching) return out;
        state.x = 1.0;
        out.contact_radius = contact_radius(p, c.r_eff, c.overlap);
        out.force = force_at(p, c.r_eff, out.contact_radius);
        out.load = std::abs(out.force + 2.0 * pulloff_force(p, c.r_eff));
        return out;
    }
    static double stiffness(const PairParams& p, double r_eff, double h) { return HertzNormal::stiffness(p, r_eff, h); }
    static double secant_stiffness(const PairParams& p, const ContactKinematics& c) {
        return (4.0 / 3.0) * p.e_eff * c.contact_radius;
    }
    // Elastic and surface energy of a contact at overlap h, from the integral of F_ne dh along
    // the curve (in a: U = 8 E* a^5 / (15 R^2) - 4 E* c a^(7/2) / (3 R) + E* c^2 a^2 / 2), taken
    // zero at touching (h = 0 on the curve): the jump onto the curve does no work, and a
    // contact that breaks at h_c leaves U(h_c) to the hysteresis.
    static double energy(const PairParams& p, double r_eff, double h) {
        const double c = std::sqrt(2.0 * M_PI * work_of_adhesion(p) / p.e_eff);
        const auto u = [&](double a) {
            return p.e_eff * (8.0 * std::pow(a, 5) / (15.0 * r_eff * r_eff) -
                              4.0 * c * std::pow(a, 3.5) / (3.0 * r_eff) + 0.5 * c * c * a * a);
        };
        return u(contact_radius(p, r_eff, h)) - u(contact_radius(p, r_eff, 0.0));
    }
};

}  // namespace demmat
