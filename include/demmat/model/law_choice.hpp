#pragma once
// Run-time choice of the contact law, resolved once per run into a compile-time ContactLaw
// (the slots) and a set of numbers (LawParameters, material.hpp), never into a branch per
// contact. Adding a law: write its slot file (like normal_hertz.hpp) and add one case here.
//
// What is a type and what is a number (docs/models.md):
//  - types (one instantiation of the force loop each): the normal elastic law, the normal
//    damping, the tangential law and, for the spring-dashpot tangential law, its sliding rule.
//    Damping: the paper's constant gamma_n (viscous), the stiffness-scaled form (tsuji, and
//    Hooke's law with a restitution given) and, for Hertz only, gamma_n calibrated from e
//    per contact: (3 + 2) x (1 + 2) = 15 laws. Beyond the paper: rolling resistance (constant
//    torque or EPSD) with either spring tangential law, 5 x 2 x 2 = 20 more, and the cohesive
//    normal laws (DMT, JKR, with viscous damping) with every tangential and rolling choice,
//    2 x (1 + 2 x 3) = 14 more: 49 in all. Combinations outside these are refused
//    (validate(LawChoice)), each with its reason.
//  - numbers: the tangential stiffness (16/3 G* a, 8 G* a or a constant), the clipping of the
//    normal force and the lever arm. Each is exactly the paper's arithmetic at its default.
#include <stdexcept>
#include <string>

#include "demmat/model/contact_law.hpp"
#include "demmat/model/damping_tsuji.hpp"
#include "demmat/model/damping_viscous.hpp"
#include "demmat/model/damping_viscous_calibrated.hpp"
#include "demmat/model/normal_cohesive.hpp"
#include "demmat/model/normal_hertz.hpp"
#include "demmat/model/normal_hooke.hpp"
#include "demmat/model/tangential_kohring_mindlin.hpp"
#include "demmat/model/rolling_resistance.hpp"
#include "demmat/model/tangential_none.hpp"

namespace demmat {

enum class NormalModel { hertz, hooke };
enum class TangentialModel { kohring_mindlin, none };
// when the Coulomb limit is reached: against the slip velocity (eq 17) or along the spring
enum class SlidingRule { slip_velocity, spring_direction };
// the normal force as the paper has it (may be attractive) or clipped at zero
enum class NormalForceRule { signed_force, clipped };
// the torque's lever arm: R - h/2 (eq 5) or R
enum class LeverArmRule { reduced, radius };
// k_t: 16/3 G* a (eq 26), 8 G* a (Mindlin) or a constant (tangential_stiffness_value, N/m)
enum class TangentialStiffness { kohring_mindlin, mindlin, constant };
// normal damping: the paper's -gamma_n m_ij v_n (eq 21) or Tsuji's -alpha(e) sqrt(m_ij F_e / h) v_n
enum class DampingRule { viscous, tsuji };
// rolling resistance (rolling_resistance.hpp): none (the paper), constant torque, or EPSD
enum class RollingModel { none, constant, epsd };
// cohesion (normal_cohesive.hpp): none (the paper), DMT or JKR on Hertz's contact
enum class CohesionModel { none, dmt, jkr };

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

// Empty when the choices compose into a law, else why not (naming the scenario keys).
std::string validate(const LawChoice& choice);

NormalModel parse_normal_model(const std::string& name);          // throws std::invalid_argument
TangentialModel parse_tangential_model(const std::string& name);  // throws std::invalid_argument
SlidingRule parse_sliding_rule(const std::string& name);          // throws std::invalid_argument
NormalForceRule parse_normal_force_rule(const std::string& name);  // throws std::invalid_argument
LeverArmRule parse_lever_arm_rule(const std::string& name);       // throws std::invalid_argument
TangentialStiffness parse_tangential_stiffness(const std::string& name);  // throws std::invalid_argument
DampingRule parse_damping_rule(const std::string& name);          // throws std::invalid_argument
RollingModel parse_rolling_model(const std::string& name);        // throws std::invalid_argument
CohesionModel parse_cohesion_model(const std::string& name);      // throws std::invalid_argument
std::string to_string(RollingModel m);
std::string to_string(CohesionModel m);
std::string to_string(NormalModel m);
std::string to_string(TangentialModel m);
std::string to_string(SlidingRule m);
std::string to_string(NormalForceRule m);
std::string to_string(LeverArmRule m);
std::string to_string(TangentialStiffness m);
std::string to_string(DampingRule m);
// One line naming every choice, for `demmat check`.
std::string describe(const LawChoice& choice);

// The numbers of the choice (the same for every pair); throws std::invalid_argument for a
// constant stiffness that is not a positive finite number.
LawParameters law_parameters(const LawChoice& choice);

// How the choice turns a restitution into damping (none: the materials' gamma_n).
LawParameters::Restitution restitution_rule(const LawChoice& choice);

// The three families of laws, each instantiated by its own translation unit (sim/force_pass_*.cpp)
// so that the force loop's 49 instantiations compile in parallel: Hertz's (the paper's and its
// damping and rolling variants), Hooke's, and the cohesive ones (DMT, JKR).
enum class LawFamily { hertz, hooke, cohesive };
inline LawFamily law_family(const LawChoice& c) {
    if (c.cohesion != CohesionModel::none) return LawFamily::cohesive;
    return c.normal == NormalModel::hooke ? LawFamily::hooke : LawFamily::hertz;
}

// Calls fn(ContactLaw<N, D, T, R>{}) for the tangential law and rolling model of `choice`.
template <class N, class D, class Fn>
decltype(auto) with_tangential_law(const LawChoice& choice, Fn&& fn) {
    if (choice.tangential == TangentialModel::none) return fn(ContactLaw<N, D, NoTangential>{});
    auto with_rolling = [&](auto tangential) -> decltype(auto) {
        using T = decltype(tangential);
        if (choice.rolling == RollingModel::constant) return fn(ContactLaw<N, D, T, ConstantTorqueRolling>{});
        if (choice.rolling == RollingModel::epsd) return fn(ContactLaw<N, D, T, EpsdRolling>{});
        return fn(ContactLaw<N, D, T>{});
    };
    if (choice.sliding == SlidingRule::spring_direction)
        return with_rolling(SpringCoulombTangential<SpringDirectionSliding>{});
    return with_rolling(KohringMindlinTangential{});
}

// fn(Law{}) for a choice of each family (law_family(choice) must be it).
template <class Fn>
decltype(auto) with_cohesive_law(const LawChoice& choice, Fn&& fn) {
    if (choice.cohesion == CohesionModel::jkr) return with_tangential_law<JkrNormal, ViscousNormalDamping>(choice, fn);
    return with_tangential_law<DmtNormal, ViscousNormalDamping>(choice, fn);
}
template <class Fn>
decltype(auto) with_hooke_law(const LawChoice& choice, Fn&& fn) {
    if (restitution_rule(choice) == LawParameters::Restitution::none)
        return with_tangential_law<HookeNormal, ViscousNormalDamping>(choice, fn);
    return with_tangential_law<HookeNormal, TsujiNormalDamping>(choice, fn);
}
template <class Fn>
decltype(auto) with_hertz_law(const LawChoice& choice, Fn&& fn) {
    using R = LawParameters::Restitution;
    const R rule = restitution_rule(choice);
    if (rule == R::tsuji) return with_tangential_law<HertzNormal, TsujiNormalDamping>(choice, fn);
    if (rule == R::hertz_viscous) return with_tangential_law<HertzNormal, CalibratedViscousDamping>(choice, fn);
    return with_tangential_law<HertzNormal, ViscousNormalDamping>(choice, fn);
}

// Calls fn(Law{}) with the ContactLaw type that `choice` names (a valid choice: validate()).
template <class Fn>
decltype(auto) with_law(const LawChoice& choice, Fn&& fn) {
    switch (law_family(choice)) {
        case LawFamily::cohesive: return with_cohesive_law(choice, fn);
        case LawFamily::hooke: return with_hooke_law(choice, fn);
        default: return with_hertz_law(choice, fn);
    }
}

}  // namespace demmat
