#pragma once
// Run-time choice of the contact law, resolved once per run into a compile-time ContactLaw
// (the slots) and a set of numbers (LawParameters, material.hpp), never into a branch per
// contact. The keys, their values and the slots they name are the registry's
// (law_registry.hpp); with_law below composes a choice's slots into its ContactLaw.
//
// What is a type and what is a number (docs/models.md):
//  - types (one instantiation of the force loop each): the normal elastic law, the normal
//    damping, the tangential law and, for the spring-dashpot tangential law, its sliding rule,
//    and the rolling resistance. Damping: the paper's constant gamma_n (viscous), the
//    stiffness-scaled form (tsuji), and, for a normal law that takes a restitution, the type
//    its restitution_damping names when the materials give e (Hertz: gamma_n calibrated from e
//    per contact; Hooke: the stiffness-scaled form). A cohesive or plastic normal law takes the
//    materials' gamma_n only. With every tangential and rolling choice (a rolling model needs
//    the spring-dashpot tangential law): 7 per normal law and damping (docs/architecture.md
//    gives the count). Combinations outside these are refused (validate(LawChoice)), each with
//    its reason.
//  - numbers: the tangential stiffness (16/3 G* a, 8 G* a or a constant), the clipping of the
//    normal force and the lever arm. Each is exactly the paper's arithmetic at its default.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "demmat/model/contact_law.hpp"
#include "demmat/model/law_registry.hpp"

namespace demmat {

struct LawChoice {
    NormalModel normal = NormalModel::hertz;
    TangentialModel tangential = TangentialModel::kohring_mindlin;
    SlidingRule sliding = SlidingRule::slip_velocity;
    NormalForceRule normal_force = NormalForceRule::signed_force;
    LeverArmRule lever_arm = LeverArmRule::reduced;
    TangentialStiffness tangential_stiffness = TangentialStiffness::kohring_mindlin;
    double tangential_stiffness_value = 0.0;  // N/m, every pair, for TangentialStiffness::constant
    DampingRule damping = DampingRule::viscous;
    // the materials give a coefficient of restitution e instead of gamma_n (MaterialDef): with
    // viscous damping, Hooke's law then gets gamma_n = 2 zeta(e) sqrt(k_n / m_ij) per contact
    // and Hertz's gamma_n is calibrated at calibration_speed (restitution.hpp)
    bool restitution_input = false;
    double calibration_speed = 1.0;  // m/s (the scenario's simulation.impact_speed)
    RollingModel rolling = RollingModel::none;
    CohesionModel cohesion = CohesionModel::none;
    // conventions of other codes, opt in (docs/models.md "Other codes' conventions"): the
    // tangential dashpot equal to the normal one, c_t = c_n (Yade's Mindlin law; here
    // gamma_t = gamma_n per pair, exact for the viscous dashpot -gamma m_ij v), and G* from the
    // arithmetic means of G and nu, G* = G_avg / (2 (2 - nu_avg)) (Yade's
    // Ip2_FrictMat_FrictMat_MindlinPhys), in place of eq 26
    bool tangential_damping_from_normal = false;
    bool shear_modulus_arithmetic = false;
};

// Empty when the choices compose into a law that this build compiles, else why not (naming the
// scenario keys).
std::string validate(const LawChoice& choice);

// The names a key takes, in the registry's order (the first is its default).
template <class E>
std::vector<std::string> choice_names() {
    std::vector<std::string> out;
    for (const auto& v : ContactKey<E>::values) out.emplace_back(v.name);
    return out;
}
// "unknown WHAT 'NAME' (expected 'a', 'b' or 'c')"
std::string unknown_value_message(std::string_view what, std::string_view name, const std::vector<std::string>& names);

// A key's value from its name, and back (the registry's names; ContactKey<E>). parse_choice
// throws std::invalid_argument naming the key's values.
template <class E>
E parse_choice(std::string_view name) {
    for (const auto& v : ContactKey<E>::values)
        if (v.name == name) return v.value;
    if constexpr (requires { ContactKey<E>::aliases; })
        for (const auto& v : ContactKey<E>::aliases)
            if (v.name == name) return v.value;
    throw std::invalid_argument(unknown_value_message(ContactKey<E>::what, name, choice_names<E>()));
}
template <class E>
std::string to_string(E value)
    requires requires { ContactKey<E>::values; }
{
    for (const auto& v : ContactKey<E>::values)
        if (v.value == value) return std::string(v.name);
    return "?";
}
inline NormalModel parse_normal_model(const std::string& name) { return parse_choice<NormalModel>(name); }
inline TangentialModel parse_tangential_model(const std::string& name) { return parse_choice<TangentialModel>(name); }
inline SlidingRule parse_sliding_rule(const std::string& name) { return parse_choice<SlidingRule>(name); }
inline NormalForceRule parse_normal_force_rule(const std::string& name) { return parse_choice<NormalForceRule>(name); }
inline LeverArmRule parse_lever_arm_rule(const std::string& name) { return parse_choice<LeverArmRule>(name); }
inline TangentialStiffness parse_tangential_stiffness(const std::string& name) {
    return parse_choice<TangentialStiffness>(name);
}
inline DampingRule parse_damping_rule(const std::string& name) { return parse_choice<DampingRule>(name); }
inline RollingModel parse_rolling_model(const std::string& name) { return parse_choice<RollingModel>(name); }
inline CohesionModel parse_cohesion_model(const std::string& name) { return parse_choice<CohesionModel>(name); }

// Empty when the energy budget (WorldConfig::energy_budget) can book the law's work, else why
// not (a normal law that declares energy_budget = false).
std::string energy_budget_refusal(const LawChoice& choice);

// One line naming every choice, for `demmat check`.
std::string describe(const LawChoice& choice);

// The numbers of the choice (the same for every pair); throws std::invalid_argument for a
// constant stiffness that is not a positive finite number.
LawParameters law_parameters(const LawChoice& choice);

// How the choice turns a restitution into damping (none: the materials' gamma_n).
LawParameters::Restitution restitution_rule(const LawChoice& choice);

// ---- composing the law -----------------------------------------------------------------
// fn(std::type_identity<Slot>{}) for the slot that `value` names in the option list (the last
// one for a value not listed: callers pass validated choices).
template <class List, std::size_t K = 0, class Fn>
decltype(auto) with_option(typename List::value_type value, Fn&& fn) {
    using Slot = std::tuple_element_t<K, typename List::slots>;
    if constexpr (K + 1 == List::size) {
        return fn(std::type_identity<Slot>{});
    } else {
        if (value == List::values[K]) return fn(std::type_identity<Slot>{});
        return with_option<List, K + 1>(value, fn);
    }
}

// The laws this build compiles: every registered composition, or with -DDEMMAT_LAWS=paper
// (a development build, and the sanitizer and fuzzing builds, CMakeLists.txt) the paper's
// laws only: Hertz or Hooke, viscous damping, the Kohring-Mindlin spring (either sliding rule:
// the vectorised kernel's two) or none, no rolling resistance, no cohesion.
template <class Law>
constexpr bool law_compiled() {
#if defined(DEMMAT_PAPER_LAWS_ONLY)
    using N = typename Law::normal_model;
    return (std::is_same_v<N, HertzNormal> || std::is_same_v<N, HookeNormal>) &&
           std::is_same_v<typename Law::damping_model, ViscousNormalDamping> &&
           std::is_same_v<typename Law::rolling_model, NoRolling>;
#else
    return true;
#endif
}
inline constexpr bool kAllLawsCompiled =
#if defined(DEMMAT_PAPER_LAWS_ONLY)
    false;
#else
    true;
#endif

namespace detail {
// The paper's law, the type a dispatch names when it must name one it cannot reach.
using PaperLaw = ContactLaw<HertzNormal, ViscousNormalDamping, KohringMindlinTangential>;

// fn(Law{}) where this build compiles Law (or, Every, for any registered law: fn then only
// asks about the type, as law_is_compiled does)
template <class Law, bool Every, class Fn>
decltype(auto) call_compiled(Fn& fn) {
    if constexpr (Every || law_compiled<Law>()) {
        return fn(Law{});
    } else {
        throw std::invalid_argument("this build compiles the paper's laws only (DEMMAT_LAWS=paper)");
        return fn(PaperLaw{});  // never reached; names the return type
    }
}

// The rolling and tangential slots of the choice, after N and D.
template <class N, class D, bool Every, class Fn>
decltype(auto) with_tangential_law(const LawChoice& choice, Fn& fn) {
    if (choice.tangential == TangentialModel::none) return call_compiled<ContactLaw<N, D, NoTangential>, Every>(fn);
    return with_option<SlidingRules>(choice.sliding, [&]<class S>(std::type_identity<S>) -> decltype(auto) {
        return with_option<RollingLaws>(choice.rolling, [&]<class R>(std::type_identity<R>) -> decltype(auto) {
            return call_compiled<ContactLaw<N, D, SpringCoulombTangential<S>, R>, Every>(fn);
        });
    });
}

// The damping slot for normal law N: the materials' gamma_n (viscous), or, for a law that takes
// a restitution, Tsuji's damping or the type its restitution_damping names when e is given.
template <class N, bool Every, class Fn>
decltype(auto) with_damping_law(const LawChoice& choice, Fn& fn) {
    if constexpr (N::takes_restitution) {
        if (choice.damping == DampingRule::tsuji) return with_tangential_law<N, TsujiNormalDamping, Every>(choice, fn);
        if (choice.restitution_input)
            return with_tangential_law<N, typename N::restitution_damping, Every>(choice, fn);
    }
    return with_tangential_law<N, ViscousNormalDamping, Every>(choice, fn);
}
}  // namespace detail

// fn(std::type_identity<N>{}) for the normal slot of the choice: the cohesive law where
// contact.cohesion names one, else contact.normal's.
template <class Fn>
decltype(auto) with_normal_slot(const LawChoice& choice, Fn&& fn) {
    if (choice.cohesion != CohesionModel::none) return with_option<CohesiveLaws>(choice.cohesion, fn);
    return with_option<NormalLaws>(choice.normal, fn);
}

// Calls fn(Law{}) with the ContactLaw type that `choice` names (a valid choice: validate();
// a law this build does not compile throws std::invalid_argument).
template <class Fn>
decltype(auto) with_law(const LawChoice& choice, Fn&& fn) {
    return with_normal_slot(choice, [&]<class N>(std::type_identity<N>) -> decltype(auto) {
        return detail::with_damping_law<N, false>(choice, fn);
    });
}

// Whether this build compiles the law `choice` names (DEMMAT_LAWS).
inline bool law_is_compiled(const LawChoice& choice) {
    const auto ask = [](auto law) { return law_compiled<decltype(law)>(); };
    return with_normal_slot(choice, [&]<class N>(std::type_identity<N>) {
        return detail::with_damping_law<N, true>(choice, ask);
    });
}

// The force pass's instantiations are spread over kLawParts translation units
// (sim/force_pass_part*.cpp) so that they compile in parallel: a law's part is its place in
// the registry's lists, counted with the rolling model fastest, modulo kLawParts.
inline constexpr std::size_t kLawParts = 3;
namespace detail {
template <class T, class Tuple>
struct IndexIn;
template <class T, class... Ts>
struct IndexIn<T, std::tuple<Ts...>> {
    static constexpr std::size_t value = [] {
        constexpr bool same[] = {std::is_same_v<T, Ts>..., false};
        std::size_t k = 0;
        while (k < sizeof...(Ts) && !same[k]) ++k;
        return k;
    }();
};
}  // namespace detail
template <class Law>
constexpr std::size_t law_part() {
    using Normals = decltype(std::tuple_cat(std::declval<NormalLaws::slots>(), std::declval<CohesiveLaws::slots>()));
    using Dampings = std::tuple<ViscousNormalDamping, TsujiNormalDamping, CalibratedViscousDamping>;
    using Tangentials = std::tuple<NoTangential, SpringCoulombTangential<SlipVelocitySliding>,
                                   SpringCoulombTangential<SpringDirectionSliding>>;
    constexpr std::size_t n = detail::IndexIn<typename Law::normal_model, Normals>::value;
    constexpr std::size_t d = detail::IndexIn<typename Law::damping_model, Dampings>::value;
    constexpr std::size_t t = detail::IndexIn<typename Law::tangential_model, Tangentials>::value;
    constexpr std::size_t r = detail::IndexIn<typename Law::rolling_model, RollingLaws::slots>::value;
    return (((n * 4 + d) * 4 + t) * 4 + r) % kLawParts;
}
inline std::size_t law_part(const LawChoice& choice) {
    return with_law(choice, [](auto law) { return law_part<decltype(law)>(); });
}

}  // namespace demmat
