#pragma once
// A contact law assembled from slots (normal elastic or cohesive, normal damping, tangential,
// rolling), eq 18:
//   F_ij = F_n,ij + F_t,ij,  and a rolling torque M_r beside it (none in the paper)
// The composition is a type, chosen once per run (see law_choice.hpp), so the force loop is
// compiled for it and makes no virtual call per contact. The same law serves particle pairs
// and particle-wall contacts. The slots' arithmetic and this composition are templates over a
// number type (core/lanes.hpp): the scalar loop evaluates them on double, the vectorised pair
// kernel (sim/pair_tile.cpp) on vectors of contacts, the same source.
//
// A contact's history record is history_width vectors, each slot's at its offset (the slots
// declare how many they keep, slot.hpp): [0] the tangential displacement delta_t (eq 16), [1]
// the rolling spring (EpsdRolling), [2] the normal law's state (JkrNormal's bond). A law that
// needs none of the later ones keeps a record of one vector.
#include <cmath>
#include <type_traits>

#include "demmat/core/inline.hpp"
#include "demmat/core/lanes.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"
#include "demmat/model/rolling_resistance.hpp"
#include "demmat/model/slot.hpp"

namespace demmat {

// Over a number type T (core/lanes.hpp): ContactForce for one contact, and the same fields for
// the lanes of the pair kernel (sim/pair_tile.cpp), which reads force, normal and sliding.
template <class T>
struct BasicContactForce {
    using V3 = vec3_t<T>;
    V3 force;          // on i from j
    T normal = T(0.0);  // signed normal component (positive = repulsive)
    mask_of<T> sliding = mask_of<T>(false);
    // false: the cohesive law says the contact no longer exists (its record is then cleared)
    mask_of<T> touching = mask_of<T>(true);
    V3 torque;  // the rolling torque on i (-torque on j); zero without rolling resistance
    // for the energy budget (docs/models.md "Energy budget"): what the force is made of, from
    // which the pass works out (only when it measures the budget, so that a run without it
    // pays nothing) what the normal and tangential dashpots dissipate; and what sliding
    // friction and rolling resistance take from the bodies' motion, W
    T elastic_normal = T(0.0), normal_velocity = T(0.0);  // F_e (cohesive: F_ne) and v_n
    V3 tangential_velocity, tangential_viscous;             // v_t and a static contact's dashpot force
    T friction_power = T(0.0), rolling_power = T(0.0);
    // |delta_t|^2 and |M_k|^2 before this step's increment; < 0: not set (a static contact's
    // delta_t - v_t dt, from its record)
    T spring_before2 = T(-1.0), rolling_before2 = T(-1.0);
    T normal_damping_power() const { return (elastic_normal - normal) * normal_velocity; }
    T tangential_damping_power() const { return dot(tangential_viscous, tangential_velocity); }
};
using ContactForce = BasicContactForce<double>;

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
        return evaluate(p, c, history, dt, true);
    }

    // The same over any number type (core/lanes.hpp): p and c a pair's PairParams and
    // ContactKinematics, or their lanes' (the pair kernel, sim/pair_tile.cpp, for the laws
    // whose normal force is one of the overlap and that have no rolling resistance); active:
    // the lanes whose results are kept (true for one contact).
    template <class P, class K, class T>
    DEMMAT_ALWAYS_INLINE static BasicContactForce<T> evaluate(const P& p, const K& c, vec3_t<T>* history, const T& dt,
                                                              const mask_of<T>& active) {
        if constexpr (normal_contact) {
            static_assert(is_scalar<T>, "a normal law with a state or an adhesion has no lanes");
            Vec3 no_state;
            const auto s = Normal::contact(p, c, has_state ? history[state_slot] : no_state);
            if (!s.touching) {
                ContactForce out;
                out.touching = false;
                return out;
            }
            ContactKinematics k = c;
            k.contact_radius = s.contact_radius;  // JKR's a, for k_t
            return resolve(p, k, s.force, s.load, history, dt, active);  // friction load |F_ne + 2 F_po|
        } else {
            return resolve(p, c, Normal::force(p, c), T(-1.0), history, dt, active);  // eqs 19-20
        }
    }

private:
    // The law from the elastic normal force on; load >= 0: the load that caps friction and
    // rolling resistance, else |F_n| (the paper's cap, eq 24)
    template <class P, class K, class T>
    DEMMAT_ALWAYS_INLINE static BasicContactForce<T> resolve(const P& p, const K& c, const T& f_elastic, const T& load,
                                                             vec3_t<T>* history, const T& dt,
                                                             const mask_of<T>& active) {
        using V3 = vec3_t<T>;
        const V3& n = c.normal;
        const T vn = dot(c.velocity, n);                         // eq 12-14
        const V3 vt = c.velocity - vn * n;                       // eq 15
        BasicContactForce<T> out;
        // eqs 21-22; the floor is -inf for the paper's signed force (the dashpot may pull near
        // separation, and friction is then capped by mu |F_n|) or 0 to clip it (no attraction,
        // cap mu max(F_n, 0)); max(x, -inf) is x exactly, so the default costs no bit. The max
        // is std::max's rule: x < floor ? floor : x.
        const T f_trial = f_elastic + Damping::force(p, c, f_elastic, vn);
        const T fn = select(f_trial < p.normal_force_floor, p.normal_force_floor, f_trial);
        out.normal = fn;
        out.elastic_normal = f_elastic;
        out.normal_velocity = vn;
        out.tangential_velocity = vt;
        const T cap = select(load >= 0.0, load, abs(fn));
        out.force = fn * n + Tangential::force(p, c, cap, vt, history[0], dt, out.sliding, out.tangential_viscous,
                                               out.friction_power, out.spring_before2, active);
        if constexpr (Rolling::has_torque) {
            static_assert(is_scalar<T>, "rolling resistance has no lanes");
            Vec3 no_spring;
            out.torque = Rolling::torque(p, c, cap, Normal::secant_stiffness(p, c),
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
