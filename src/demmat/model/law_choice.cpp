#include "demmat/model/law_choice.hpp"

#include <cmath>
#include <fmt/format.h>

namespace demmat {

NormalModel parse_normal_model(const std::string& name) {
    if (name == "hertz") return NormalModel::hertz;
    if (name == "hooke") return NormalModel::hooke;
    throw std::invalid_argument("unknown normal contact model '" + name + "' (expected 'hertz' or 'hooke')");
}

TangentialModel parse_tangential_model(const std::string& name) {
    if (name == "kohring_mindlin" || name == "mindlin") return TangentialModel::kohring_mindlin;
    if (name == "none") return TangentialModel::none;
    throw std::invalid_argument("unknown tangential contact model '" + name +
                                "' (expected 'kohring_mindlin' or 'none')");
}

SlidingRule parse_sliding_rule(const std::string& name) {
    if (name == "slip_velocity") return SlidingRule::slip_velocity;
    if (name == "spring_direction") return SlidingRule::spring_direction;
    throw std::invalid_argument("unknown sliding rule '" + name + "' (expected 'slip_velocity' or 'spring_direction')");
}

NormalForceRule parse_normal_force_rule(const std::string& name) {
    if (name == "signed") return NormalForceRule::signed_force;
    if (name == "clipped") return NormalForceRule::clipped;
    throw std::invalid_argument("unknown normal force rule '" + name + "' (expected 'signed' or 'clipped')");
}

LeverArmRule parse_lever_arm_rule(const std::string& name) {
    if (name == "reduced") return LeverArmRule::reduced;
    if (name == "radius") return LeverArmRule::radius;
    throw std::invalid_argument("unknown lever arm rule '" + name + "' (expected 'reduced' or 'radius')");
}

TangentialStiffness parse_tangential_stiffness(const std::string& name) {
    if (name == "kohring_mindlin") return TangentialStiffness::kohring_mindlin;
    if (name == "mindlin") return TangentialStiffness::mindlin;
    if (name == "constant") return TangentialStiffness::constant;
    throw std::invalid_argument("unknown tangential stiffness '" + name +
                                "' (expected 'kohring_mindlin', 'mindlin' or 'constant')");
}

DampingRule parse_damping_rule(const std::string& name) {
    if (name == "viscous") return DampingRule::viscous;
    if (name == "tsuji") return DampingRule::tsuji;
    throw std::invalid_argument("unknown normal damping '" + name + "' (expected 'viscous' or 'tsuji')");
}

RollingModel parse_rolling_model(const std::string& name) {
    if (name == "none") return RollingModel::none;
    if (name == "constant") return RollingModel::constant;
    if (name == "epsd") return RollingModel::epsd;
    throw std::invalid_argument("unknown rolling resistance model '" + name + "' (expected 'none', 'constant' or 'epsd')");
}

CohesionModel parse_cohesion_model(const std::string& name) {
    if (name == "none") return CohesionModel::none;
    if (name == "dmt") return CohesionModel::dmt;
    if (name == "jkr") return CohesionModel::jkr;
    throw std::invalid_argument("unknown cohesion model '" + name + "' (expected 'none', 'dmt' or 'jkr')");
}

std::string to_string(RollingModel m) {
    return m == RollingModel::constant ? "constant" : m == RollingModel::epsd ? "epsd" : "none";
}
std::string to_string(CohesionModel m) { return m == CohesionModel::dmt ? "dmt" : m == CohesionModel::jkr ? "jkr" : "none"; }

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
    return {};
}

std::string to_string(DampingRule m) { return m == DampingRule::tsuji ? "tsuji" : "viscous"; }

LawParameters::Restitution restitution_rule(const LawChoice& c) {
    using R = LawParameters::Restitution;
    if (c.damping == DampingRule::tsuji) return R::tsuji;
    if (!c.restitution_input) return R::none;
    return c.normal == NormalModel::hooke ? R::hooke_scaled : R::hertz_viscous;
}

std::string to_string(NormalModel m) { return m == NormalModel::hooke ? "hooke" : "hertz"; }
std::string to_string(TangentialModel m) { return m == TangentialModel::none ? "none" : "kohring_mindlin"; }
std::string to_string(SlidingRule m) { return m == SlidingRule::spring_direction ? "spring_direction" : "slip_velocity"; }
std::string to_string(NormalForceRule m) { return m == NormalForceRule::clipped ? "clipped" : "signed"; }
std::string to_string(LeverArmRule m) { return m == LeverArmRule::radius ? "radius" : "reduced"; }
std::string to_string(TangentialStiffness m) {
    switch (m) {
        case TangentialStiffness::mindlin: return "mindlin";
        case TangentialStiffness::constant: return "constant";
        default: return "kohring_mindlin";
    }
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

LawParameters law_parameters(const LawChoice& c) {
    LawParameters p;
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
