#pragma once
// What each slot of the composed contact law (ContactLaw, contact_law.hpp) declares about
// itself, stated as C++20 concepts, and the material parameters a slot may add to the paper's.
// The registry (law_registry.hpp) lists the slots; everything a run needs to know about a law
// beyond its arithmetic (its scenario name, the history its contacts keep, whether its contacts
// last beyond touching, its collision time for the time-step rules, whether a restitution can
// set its damping, its material parameters) is read from these declarations, so a new law is
// its slot file and its registry line.
#include <concepts>
#include <cstddef>
#include <limits>
#include <span>
#include <string_view>

#include "demmat/core/vec3.hpp"
#include "demmat/model/contact_kinematics.hpp"
#include "demmat/model/material.hpp"

namespace demmat {

// A material value a slot reads beyond those MaterialDef names (E, nu, G, gamma_n, gamma_t, mu,
// density, e, mu_r, rolling_damping, surface_energy): its key in [materials.NAME] and in a
// pair's table [materials.A.pairs.B], its unit and meaning (for messages and `check`), the
// range it must lie in (lo < x <= hi with lo_open, else lo <= x <= hi), its default (NaN:
// required of every material while the slot is in use), and whether it is a stiffness (the
// settling aid's stiffness scale then scales it as it scales E*). A pair's value is the
// geometric mean of its materials' (the rule of every mixed value but E* and G*, material.hpp),
// unless the pair gives its own. The registry hands each parameter its place in
// MaterialDef::law_values and PairParams::law_values; the slot reads it with
// law_value<Slot, K>(pair).
struct LawParameter {
    std::string_view key, unit, meaning;
    double lo = 0.0, hi = std::numeric_limits<double>::infinity();
    bool lo_open = true;
    double fallback = std::numeric_limits<double>::quiet_NaN();
    bool stiffness = false;
    bool contains(double x) const { return (lo_open ? x > lo : x >= lo) && x <= hi; }
};

// The K-th parameter a slot declares, of one pair: defined by the registry (law_registry.hpp),
// which knows each slot's offset.
template <class Slot, std::size_t K>
double law_value(const PairParams& p);

// The normal force of a law whose contacts keep a state or carry adhesion (contact()): whether
// the contact exists (false: its record is cleared), the normal force F_ne (positive =
// repulsive), the load that caps friction and rolling resistance (< 0: |F_n|, the paper's cap,
// eq 24) and the contact radius the tangential stiffness reads.
struct NormalContact {
    bool touching = false;
    double force = 0, load = 0, contact_radius = 0;
};

template <class S>
concept NamedSlot = requires {
    { S::name } -> std::convertible_to<std::string_view>;
};

// The material parameters a slot declares (none for most).
template <class S>
constexpr std::span<const LawParameter> slot_parameters() {
    if constexpr (requires { S::parameters; }) return S::parameters;
    else return {};
}

// The normal elastic (or elastic-adhesive, or elastic-plastic) law, eqs 19-20. Either a force
// of the overlap, force(p, c), or a contact with a state vector (history slot 2 on) or an
// adhesion, contact(p, c, state). Declares:
//   history_vectors    the state it keeps in the contact's record (0 or more vectors)
//   outlasts_touching  whether its contacts can last beyond touching (the lists then reach
//                      pulloff_separation beyond it)
//   takes_restitution  whether a restitution e can set its damping (DampingRule::tsuji, or e
//                      in the materials, with restitution_damping the type that then damps it
//                      and restitution_rule how e becomes the damping number)
//   collision_time, peak_stiffness   T_c of a head-on impact at speed v and the largest dF/dh
//                      on the way (time_step.hpp: the T_c/30 rule and Cundall-Strack's step)
//   secant_stiffness   F / h at the contact (the rolling spring's k_n)
//   energy             the elastic energy at an overlap (the energy budget)
template <class N>
concept NormalSlot = NamedSlot<N> && requires(const PairParams& p, const ContactKinematics& c, double x, Vec3& state) {
    { N::history_vectors } -> std::convertible_to<std::size_t>;
    { N::outlasts_touching } -> std::convertible_to<bool>;
    { N::takes_restitution } -> std::convertible_to<bool>;
    { N::collision_time(p, x, x, x) } -> std::same_as<double>;
    { N::peak_stiffness(p, x, x, x) } -> std::same_as<double>;
    { N::secant_stiffness(p, c) } -> std::same_as<double>;
    { N::energy(p, x, x) } -> std::same_as<double>;
} && (requires(const PairParams& p, const ContactKinematics& c) {
    { N::force(p, c) } -> std::same_as<double>;
} || requires(const PairParams& p, const ContactKinematics& c, Vec3& state) {
    { N::contact(p, c, state) } -> std::same_as<NormalContact>;
});

// Normal damping, eqs 21-22: the signed damping force along n from the elastic force and v_n.
template <class D>
concept DampingSlot = NamedSlot<D> && requires(const PairParams& p, const ContactKinematics& c, double x) {
    { D::force(p, c, x, x) } -> std::same_as<double>;
};

// The Coulomb limit's sliding force (eq 17 or the spring's direction).
template <class S>
concept SlidingSlot = NamedSlot<S> && requires(const Vec3& v, double x, Vec3& spring) {
    { S::slide(v, v, x, x, v, spring, x) } -> std::same_as<Vec3>;
};

// The tangential law, eqs 16 and 23-27: history_vectors of record from slot 0 (the spring).
template <class T>
concept TangentialSlot = NamedSlot<T> && requires(const PairParams& p, const ContactKinematics& c, double x,
                                                  const Vec3& v, Vec3& spring, bool& flag) {
    { T::history_vectors } -> std::convertible_to<std::size_t>;
    { T::force(p, c, x, v, spring, x, flag, spring, x, x) } -> std::same_as<Vec3>;
    { T::energy(p, c, v) } -> std::same_as<double>;
};

// Rolling resistance: a couple M_r from the relative rolling, history_vectors of record from
// slot 1.
template <class R>
concept RollingSlot = NamedSlot<R> && requires(const PairParams& p, const ContactKinematics& c, double x, Vec3& spring,
                                               double& out) {
    { R::history_vectors } -> std::convertible_to<std::size_t>;
    { R::has_torque } -> std::convertible_to<bool>;
    { R::torque(p, c, x, x, spring, x, out, out) } -> std::same_as<Vec3>;
};

}  // namespace demmat
