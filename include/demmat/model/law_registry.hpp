#pragma once
// The registry of the contact law: for each key of the scenario's [contact] table that chooses
// a slot of the composed law (ContactLaw, contact_law.hpp), the values it takes and the slot
// type each names; for the keys that choose a number, their values' names. Parsing, the allowed
// values, to_string, the composition of a run's law (with_law, law_choice.hpp), the set this
// build compiles, the time-step rules' collision time, and the laws' material parameters (in
// the scenario, in Python, in checkpoints) all read this file and the slots' own declarations
// (slot.hpp); nothing else lists the laws.
//
// Adding a law: its slot file, with the declarations slot.hpp asks for, and one line below (its
// value in the key's enum and its Option, side by side).
#include <array>
#include <cstddef>
#include <span>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

#include "demmat/model/damping_tsuji.hpp"
#include "demmat/model/damping_viscous.hpp"
#include "demmat/model/damping_viscous_calibrated.hpp"
#include "demmat/model/normal_cohesive.hpp"
#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/normal_hooke.hpp"
#include "demmat/model/normal_walton_braun.hpp"
#include "demmat/model/rolling_resistance.hpp"
#include "demmat/model/slot.hpp"
#include "demmat/model/tangential_kohring_mindlin.hpp"
#include "demmat/model/tangential_none.hpp"

namespace demmat {

// A value of a key and the slot it names.
template <auto Value, class Slot>
struct Option {
    static constexpr auto value = Value;
    using slot = Slot;
    static constexpr std::string_view name = Slot::name;
};

// A key's options, in the order the scenario's messages list them; the first is the default.
template <class... Options>
struct OptionList {
    using value_type = std::common_type_t<std::remove_cv_t<decltype(Options::value)>...>;
    static constexpr std::size_t size = sizeof...(Options);
    static constexpr std::array<value_type, size> values{Options::value...};
    static constexpr std::array<std::string_view, size> names{Options::name...};
    using slots = std::tuple<typename Options::slot...>;
};

// ---- the keys that choose a slot -------------------------------------------------------
// contact.normal: the normal elastic law (eqs 19-20)
enum class NormalModel { hertz, hooke, walton_braun };
using NormalLaws = OptionList<Option<NormalModel::hertz, HertzNormal>,  //
                              Option<NormalModel::hooke, HookeNormal>,  //
                              Option<NormalModel::walton_braun, WaltonBraunNormal>>;
// contact.cohesion: an adhesive normal law in place of Hertz's ("none": the normal law's own)
enum class CohesionModel { none, dmt, jkr };
using CohesiveLaws = OptionList<Option<CohesionModel::dmt, DmtNormal>,  //
                                Option<CohesionModel::jkr, JkrNormal>>;
// contact.damping: normal damping (eqs 21-22); a law that takes a restitution names the type
// that e in the materials selects (NormalSlot::restitution_damping)
enum class DampingRule { viscous, tsuji };
using DampingLaws = OptionList<Option<DampingRule::viscous, ViscousNormalDamping>,  //
                               Option<DampingRule::tsuji, TsujiNormalDamping>>;
// contact.tangential: the tangential law (eqs 16, 23-27)
enum class TangentialModel { kohring_mindlin, none };
using TangentialLaws = OptionList<Option<TangentialModel::kohring_mindlin, KohringMindlinTangential>,  //
                                  Option<TangentialModel::none, NoTangential>>;
// contact.sliding: the spring-dashpot tangential law's force at the Coulomb limit
enum class SlidingRule { slip_velocity, spring_direction };
using SlidingRules = OptionList<Option<SlidingRule::slip_velocity, SlipVelocitySliding>,  //
                                Option<SlidingRule::spring_direction, SpringDirectionSliding>>;
// contact.rolling: rolling resistance (rolling_resistance.hpp)
enum class RollingModel { none, constant, epsd };
using RollingLaws = OptionList<Option<RollingModel::none, NoRolling>,                 //
                               Option<RollingModel::constant, ConstantTorqueRolling>,  //
                               Option<RollingModel::epsd, EpsdRolling>>;

// ---- the keys that choose a number (LawParameters, material.hpp) -----------------------
// the normal force as the paper has it (may be attractive) or clipped at zero
enum class NormalForceRule { signed_force, clipped };
// the torque's lever arm: R - h/2 (eq 5) or R
enum class LeverArmRule { reduced, radius };
// k_t: 16/3 G* a (eq 26), 8 G* a (Mindlin) or a constant (contact.k_t, N/m)
enum class TangentialStiffness { kohring_mindlin, mindlin, constant };

template <class E>
struct NamedValue {
    E value;
    std::string_view name;
};

// A key of [contact]: its name, what its values are (for messages), and its values' names.
template <class E>
struct ContactKey;

template <class List>
constexpr auto named_values() {
    using E = typename List::value_type;
    std::array<NamedValue<E>, List::size> out{};
    for (std::size_t k = 0; k < List::size; ++k) out[k] = {List::values[k], List::names[k]};
    return out;
}

template <>
struct ContactKey<NormalModel> {
    static constexpr std::string_view key = "normal", what = "normal contact model";
    static constexpr auto values = named_values<NormalLaws>();
};
template <>
struct ContactKey<CohesionModel> {
    static constexpr std::string_view key = "cohesion", what = "cohesion model";
    static constexpr auto values = [] {
        std::array<NamedValue<CohesionModel>, CohesiveLaws::size + 1> out{};
        out[0] = {CohesionModel::none, "none"};
        for (std::size_t k = 0; k < CohesiveLaws::size; ++k) out[k + 1] = named_values<CohesiveLaws>()[k];
        return out;
    }();
};
template <>
struct ContactKey<DampingRule> {
    static constexpr std::string_view key = "damping", what = "normal damping";
    static constexpr auto values = named_values<DampingLaws>();
};
template <>
struct ContactKey<TangentialModel> {
    static constexpr std::string_view key = "tangential", what = "tangential contact model";
    static constexpr auto values = named_values<TangentialLaws>();
    // an older name, still read (never written)
    static constexpr std::array<NamedValue<TangentialModel>, 1> aliases{{{TangentialModel::kohring_mindlin, "mindlin"}}};
};
template <>
struct ContactKey<SlidingRule> {
    static constexpr std::string_view key = "sliding", what = "sliding rule";
    static constexpr auto values = named_values<SlidingRules>();
};
template <>
struct ContactKey<RollingModel> {
    static constexpr std::string_view key = "rolling", what = "rolling resistance model";
    static constexpr auto values = named_values<RollingLaws>();
};
template <>
struct ContactKey<NormalForceRule> {
    static constexpr std::string_view key = "normal_force", what = "normal force rule";
    static constexpr std::array<NamedValue<NormalForceRule>, 2> values{
        {{NormalForceRule::signed_force, "signed"}, {NormalForceRule::clipped, "clipped"}}};
};
template <>
struct ContactKey<LeverArmRule> {
    static constexpr std::string_view key = "lever_arm", what = "lever arm rule";
    static constexpr std::array<NamedValue<LeverArmRule>, 2> values{
        {{LeverArmRule::reduced, "reduced"}, {LeverArmRule::radius, "radius"}}};
};
template <>
struct ContactKey<TangentialStiffness> {
    static constexpr std::string_view key = "tangential_stiffness", what = "tangential stiffness";
    static constexpr std::array<NamedValue<TangentialStiffness>, 3> values{
        {{TangentialStiffness::kohring_mindlin, "kohring_mindlin"},
         {TangentialStiffness::mindlin, "mindlin"},
         {TangentialStiffness::constant, "constant"}}};
};

// ---- the slots' own parameters -----------------------------------------------------------
// Every slot the registry lists, in one list: the order in which their parameters get their
// places in MaterialDef::law_values.
template <class... Lists>
using AllSlots = decltype(std::tuple_cat(std::declval<typename Lists::slots>()...));
using RegisteredSlots = AllSlots<NormalLaws, CohesiveLaws, DampingLaws, TangentialLaws, SlidingRules, RollingLaws>;

template <class Slot, class Tuple>
struct ParameterOffset;
template <class Slot, class First, class... Rest>
struct ParameterOffset<Slot, std::tuple<First, Rest...>> {
    static constexpr std::size_t value =
        std::is_same_v<Slot, First> ? 0 : slot_parameters<First>().size() + ParameterOffset<Slot, std::tuple<Rest...>>::value;
};
template <class Slot>
struct ParameterOffset<Slot, std::tuple<>> {
    static constexpr std::size_t value = 0;
};

// Where a slot's parameters start in the law values.
template <class Slot>
inline constexpr std::size_t law_value_offset = ParameterOffset<Slot, RegisteredSlots>::value;

template <class Slot, std::size_t K>
double law_value(const PairParams& p) {
    static_assert(K < slot_parameters<Slot>().size(), "the slot declares fewer parameters");
    return p.law_values[law_value_offset<Slot> + K];
}

// A declared parameter, with the slot key and value that use it (for messages: "k1, which
// contact.normal = \"walton_braun\" reads").
struct RegisteredParameter {
    LawParameter parameter;
    std::string_view slot;  // the slot's name
};

inline constexpr auto registered_parameters = [] {
    constexpr std::size_t count = std::apply(
        [](auto... slot) { return (std::size_t{0} + ... + slot_parameters<decltype(slot)>().size()); },
        RegisteredSlots{});
    std::array<RegisteredParameter, count> out{};
    std::size_t k = 0;
    std::apply(
        [&](auto... slot) {
            (
                [&] {
                    using S = decltype(slot);
                    for (const auto& p : slot_parameters<S>()) out[k++] = {p, S::name};
                }(),
                ...);
        },
        RegisteredSlots{});
    return out;
}();
static_assert(registered_parameters.size() <= kLawValueCapacity,
              "the laws declare more parameters than MaterialDef::law_values holds: raise kLawValueCapacity");

}  // namespace demmat
