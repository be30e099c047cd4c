#include "demmat/model/law_choice.hpp"

#include <cmath>
#include <fmt/format.h>

namespace demmat {

std::string unknown_value_message(std::string_view what, std::string_view name, const std::vector<std::string>& names) {
    std::string expected;
    for (std::size_t k = 0; k < names.size(); ++k) {
        if (k > 0) expected += k + 1 == names.size() ? " or " : ", ";
        expected += "'" + names[k] + "'";
    }
    return fmt::format("unknown {} '{}' (expected {})", what, name, expected);
}

std::string validate(const LawChoice& c) {
    if (c.rolling != RollingModel::none && c.tangential == TangentialModel::none)
        return "contact.rolling needs a tangential law (contact.tangential = \"kohring_mindlin\"): without "
               "friction a sphere slides and does not roll";
    if (c.cohesion != CohesionModel::none) {
        const std::string law = "contact.cohesion = \"" + to_string(c.cohesion) + "\"";
        if (c.normal != NormalModel::hertz) return law + " is Hertz's contact with adhesion: it needs contact.normal = \"hertz\"";
        if (c.damping != DampingRule::viscous || c.restitution_input)
            return law + " takes the materials' gamma_n (viscous damping): the restitution e and Tsuji's damping "
                         "assume a contact without adhesion";
        if (c.normal_force == NormalForceRule::clipped)
            return law + " is attractive by design: contact.normal_force = \"clipped\" would remove the adhesion";
    }
    const bool takes_restitution =
        with_normal_slot(c, []<class N>(std::type_identity<N>) { return N::takes_restitution; });
    if (c.cohesion == CohesionModel::none && !takes_restitution &&
        (c.damping != DampingRule::viscous || c.restitution_input))
        return fmt::format("contact.normal = \"{}\" takes the materials' gamma_n (viscous damping), not a restitution "
                           "e nor Tsuji's damping (docs/models.md)",
                           to_string(c.normal));
    if (!kAllLawsCompiled && !law_is_compiled(c))
        return fmt::format("this build compiles the paper's laws only (built with -DDEMMAT_LAWS=paper), not {}: "
                           "build with -DDEMMAT_LAWS=all",
                           describe(c));
    return {};
}


LawParameters::Restitution restitution_rule(const LawChoice& c) {
    using R = LawParameters::Restitution;
    if (c.damping == DampingRule::tsuji) return R::tsuji;
    if (!c.restitution_input) return R::none;
    // the normal law's own rule (NormalSlot::restitution_rule); a law that takes none is refused
    // by validate()
    return with_normal_slot(c, []<class N>(std::type_identity<N>) {
        if constexpr (N::takes_restitution) return N::restitution_rule;
        else return R::none;
    });
}

std::string describe(const LawChoice& c) {
    std::string tangential = to_string(c.tangential);
    if (c.tangential != TangentialModel::none) {
        const std::string k = c.tangential_stiffness == TangentialStiffness::constant
                                  ? fmt::format("constant k_t = {:g} N/m", c.tangential_stiffness_value)
                              : c.tangential_stiffness == TangentialStiffness::mindlin ? "k_t = 8 G* a"
                                                                                        : "k_t = 16/3 G* a";
        tangential += fmt::format(" ({}, sliding {})", k, to_string(c.sliding));
    }
    std::string damping;  // nothing for the paper's gamma_n, so that line stays as it was
    switch (restitution_rule(c)) {
        case LawParameters::Restitution::none: break;
        case LawParameters::Restitution::hooke_scaled: damping = "viscous damping from e (exact for Hooke)"; break;
        case LawParameters::Restitution::hertz_viscous:
            damping = fmt::format("viscous damping from e, calibrated at {:g} m/s", c.calibration_speed);
            break;
        case LawParameters::Restitution::tsuji: damping = "tsuji damping from e"; break;
    }
    // the extra choices only when made, so that the paper's line stays as it was
    std::string extra;
    if (c.rolling != RollingModel::none) extra += fmt::format("; rolling resistance {}", to_string(c.rolling));
    if (c.cohesion != CohesionModel::none) extra += fmt::format("; cohesion {}", to_string(c.cohesion));
    if (c.tangential_damping_from_normal) extra += "; tangential damping = normal (gamma_t = gamma_n)";
    if (c.shear_modulus_arithmetic) extra += "; G* from arithmetic means of G and nu";
    return fmt::format("{} normal ({} force{}), {} tangential; lever arm {}{}", to_string(c.normal),
                       to_string(c.normal_force), damping.empty() ? "" : ", " + damping, tangential,
                       c.lever_arm == LeverArmRule::radius ? "R" : "R - h/2", extra);
}

std::string energy_budget_refusal(const LawChoice& c) {
    return with_normal_slot(c, []<class N>(std::type_identity<N>) -> std::string {
        if constexpr (requires { N::energy_budget; })
            if (!N::energy_budget)
                return fmt::format("the {} law's work is not booked by the energy budget ({}): turn "
                                   "output.energy_budget off",
                                   N::name, N::energy_budget_reason);
        return {};
    });
}

namespace {
// The law's slots' parameters that have no default are required of every pair.
template <class Slot>
void require_parameters(LawParameters& p) {
    const auto declared = slot_parameters<Slot>();
    for (std::size_t k = 0; k < declared.size(); ++k)
        if (std::isnan(declared[k].fallback)) p.required_values[law_value_offset<Slot> + k] = true;
}
}  // namespace

LawParameters law_parameters(const LawChoice& c) {
    LawParameters p;
    with_law(c, [&](auto law) {
        using Law = decltype(law);
        require_parameters<typename Law::normal_model>(p);
        require_parameters<typename Law::damping_model>(p);
        require_parameters<typename Law::tangential_model>(p);
        require_parameters<typename Law::rolling_model>(p);
    });
    switch (c.tangential_stiffness) {
        case TangentialStiffness::kohring_mindlin: break;  // the defaults: 16/3 G* a
        case TangentialStiffness::mindlin: p.tangential_stiffness_factor = 8.0; break;
        case TangentialStiffness::constant:
            if (!(c.tangential_stiffness_value > 0) || !std::isfinite(c.tangential_stiffness_value))
                throw std::invalid_argument(fmt::format("a constant tangential stiffness must be a positive number of "
                                                        "N/m, got {}",
                                                        c.tangential_stiffness_value));
            p.tangential_stiffness_factor = 0.0;
            p.tangential_stiffness_constant = c.tangential_stiffness_value;
            break;
    }
    if (c.normal_force == NormalForceRule::clipped) p.normal_force_floor = 0.0;
    if (c.lever_arm == LeverArmRule::radius) p.lever.overlap_fraction = 0.0;
    p.restitution = restitution_rule(c);
    p.calibration_speed = c.calibration_speed;
    p.tangential_damping_from_normal = c.tangential_damping_from_normal;
    p.shear_modulus_arithmetic = c.shear_modulus_arithmetic;
    return p;
}

}  // namespace demmat
