#pragma once
// A contact law assembled from slots (normal elastic or cohesive, normal damping, tangential,
// rolling), eq 18:
//   F_ij = F_n,ij + F_t,ij,  and a rolling torque M_r beside it (none in the paper)
// The composition is a type, chosen once per run (see law_choice.hpp), so the force loop is
// compiled for it and makes no virtual call per contact. The same law serves particle pairs
// and particle-wall contacts.
//
// A contact's history record is history_width vectors, each slot's at its offset (the slots
// declare how many they keep, slot.hpp): [0] the tangential displacement delta_t (eq 16), [1]
// the rolling spring (EpsdRolling), [2] the normal law's state (JkrNormal's bond). A law that
// needs none of the later ones keeps a record of one vector.
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "demmat/core/inline.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"
#include "demmat/model/rolling_resistance.hpp"
#include "demmat/model/slot.hpp"

namespace demmat {

struct ContactForce {
    Vec3 force;          // on i from j
    double normal = 0;   // signed normal component (positive = repulsive)
    bool sliding = false;
    // false: the cohesive law says the contact no longer exists (its record is then cleared)
    bool touching = true;
    Vec3 torque;  // the rolling torque on i (-torque on j); zero without rolling resistance
    // for the energy budget (docs/models.md "Energy budget"): what the force is made of, from
    // which the pass works out (only when it measures the budget, so that a run without it
    // pays nothing) what the normal and tangential dashpots dissipate; and what sliding
    // friction and rolling resistance take from the bodies' motion, W
    double elastic_normal = 0, normal_velocity = 0;  // F_e (cohesive: F_ne) and v_n
    Vec3 tangential_velocity, tangential_viscous;     // v_t and a static contact's dashpot force
    double friction_power = 0, rolling_power = 0;
    // |delta_t|^2 and |M_k|^2 before this step's increment; < 0: not set (a static contact's
    // delta_t - v_t dt, from its record)
    double spring_before2 = -1, rolling_before2 = -1;
    double normal_damping_power() const { return (elastic_normal - normal) * normal_velocity; }
    double tangential_damping_power() const { return dot(tangential_viscous, tangential_velocity); }
};

template <NormalSlot Normal, DampingSlot Damping, TangentialSlot Tangential, RollingSlot Rolling = NoRolling>
struct ContactLaw {
    using normal_model = Normal;
    using damping_model = Damping;
    using tangential_model = Tangential;
    using rolling_model = Rolling;
    static constexpr bool has_history = Tangential::has_history || Rolling::has_history;
    // the normal law gives contact() (a state, an adhesion), not a force of the overlap alone
    static constexpr bool normal_contact = requires(const PairParams& p, const ContactKinematics& c, Vec3& s) {
        Normal::contact(p, c, s);
    };
    static constexpr bool has_state = Normal::history_vectors > 0;
    // The record's layout, each slot's vectors at its offset: the tangential spring at 0, the
    // rolling spring at 1, the normal law's state from 2; a law keeps the prefix it needs, and
    // at least the one vector every list's record has.
    static constexpr std::size_t tangential_slot = 0, rolling_slot = 1, state_slot = 2;
    static_assert(Tangential::history_vectors <= rolling_slot - tangential_slot &&
                  Rolling::history_vectors <= state_slot - rolling_slot);
    static constexpr std::size_t history_width =
        has_state ? state_slot + Normal::history_vectors : rolling_slot + Rolling::history_vectors;
    // a contact can outlast touching (the geometry must hand over separated pairs within the
    // contact reach, and the law decides)
    static constexpr bool outlasts_touching = Normal::outlasts_touching;

    // history: the contact's record (history_width vectors); dt: the time the history
    // integrates over (0: evaluate without advancing it)
    DEMMAT_ALWAYS_INLINE static ContactForce evaluate(const PairParams& p, const ContactKinematics& c, Vec3* history,
                                                      double dt) {
        if constexpr (normal_contact) {
            Vec3 no_state;
            const auto s = Normal::contact(p, c, has_state ? history[state_slot] : no_state);
            if (!s.touching) {
                ContactForce out;
                out.touching = false;
                return out;
            }
            ContactKinematics k = c;
            k.contact_radius = s.contact_radius;  // JKR's a, for k_t
            return resolve(p, k, s.force, s.load, history, dt);  // friction load |F_ne + 2 F_po|
        } else {
            return resolve(p, c, Normal::force(p, c), -1.0, history, dt);  // eqs 19-20
        }
    }

private:
    // The law from the elastic normal force on; load >= 0: the load that caps friction and
    // rolling resistance, else |F_n| (the paper's cap, eq 24)
    DEMMAT_ALWAYS_INLINE static ContactForce resolve(const PairParams& p, const ContactKinematics& c, double f_elastic, double load,
                                Vec3* history, double dt) {
        const Vec3& n = c.normal;
        const double vn = dot(c.velocity, n);                   // eq 12-14
        const Vec3 vt = c.velocity - vn * n;                     // eq 15
        ContactForce out;
        // eqs 21-22; the floor is -inf for the paper's signed force (the dashpot may pull near
        // separation, and friction is then capped by mu |F_n|) or 0 to clip it (no attraction,
        // cap mu max(F_n, 0)); max(x, -inf) is x exactly, so the default costs no bit
        const double fn = std::max(f_elastic + Damping::force(p, c, f_elastic, vn), p.normal_force_floor);
        out.normal = fn;
        out.elastic_normal = f_elastic;
        out.normal_velocity = vn;
        out.tangential_velocity = vt;
        if (!(load >= 0.0)) load = std::abs(fn);
        out.force = fn * n + Tangential::force(p, c, load, vt, history[0], dt, out.sliding, out.tangential_viscous,
                                               out.friction_power, out.spring_before2);
        if constexpr (Rolling::has_torque) {
            Vec3 no_spring;
            out.torque = Rolling::torque(p, c, load, Normal::secant_stiffness(p, c),
                                         Rolling::has_history ? history[rolling_slot] : no_spring, dt,
                                         out.rolling_power, out.rolling_before2);
        }
        return out;
    }

public:
    // With delta_t alone: for a law whose record is wider, the rest of it starts empty and is
    // not kept (a rolling spring, a JKR contact's state).
    static ContactForce evaluate(const PairParams& p, const ContactKinematics& c, Vec3& delta_t, double dt) {
        if constexpr (history_width == 1) {
            return evaluate(p, c, &delta_t, dt);
        } else {
            Vec3 record[history_width] = {delta_t};
            const ContactForce f = evaluate(p, c, record, dt);
            delta_t = record[0];
            return f;
        }
    }
};

}  // namespace demmat
