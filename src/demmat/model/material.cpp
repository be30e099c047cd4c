#include "demmat/model/material.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "demmat/model/law_registry.hpp"
#include "demmat/model/restitution.hpp"

namespace demmat {

PairParams mix(const Material& a, const Material& b) {
    const double ea = a.def.youngs_modulus, eb = b.def.youngs_modulus;
    const double na = a.def.poisson_ratio, nb = b.def.poisson_ratio;
    const double ga = a.shear_modulus, gb = b.shear_modulus;
    PairParams p;
    p.e_eff = ea * eb / (ea * (1.0 - nb * nb) + eb * (1.0 - na * na));                 // eq 19
    p.g_eff = (ga > 0 && gb > 0) ? ga * gb / (ga * (2.0 - nb) + gb * (2.0 - na)) : 0.0;  // eq 26
    p.gamma_n = std::sqrt(a.def.gamma_n * b.def.gamma_n);
    p.gamma_t = std::sqrt(a.def.gamma_t * b.def.gamma_t);
    p.friction = std::sqrt(a.def.friction * b.def.friction);
    p.rolling_friction = std::sqrt(a.def.rolling_friction * b.def.rolling_friction);
    p.rolling_damping = std::sqrt(a.def.rolling_damping * b.def.rolling_damping);
    p.surface_energy = std::sqrt(a.def.surface_energy * b.def.surface_energy);
    // the laws' own parameters (slot.hpp): a material that does not give one has its default
    for (std::size_t k = 0; k < registered_parameters.size(); ++k) {
        const double fallback = registered_parameters[k].parameter.fallback;
        const double va = a.def.law_values[k], vb = b.def.law_values[k];
        p.law_values[k] = std::sqrt((std::isnan(va) ? fallback : va) * (std::isnan(vb) ? fallback : vb));
    }
    for (const auto* m : {&a, &b})
        for (const auto& pr : m->def.pair_restitution)
            if (pr.partner == (m == &a ? b : a).def.name) {
                for (std::size_t k = 0; k < registered_parameters.size(); ++k)
                    if (!std::isnan(pr.law_values[k])) p.law_values[k] = pr.law_values[k];
                if (pr.rolling_friction >= 0) p.rolling_friction = pr.rolling_friction;
                if (pr.surface_energy >= 0) p.surface_energy = pr.surface_energy;
                if (pr.friction >= 0) p.friction = pr.friction;
                if (pr.gamma_n >= 0) p.gamma_n = pr.gamma_n;
                if (pr.gamma_t >= 0) p.gamma_t = pr.gamma_t;
                if (pr.rolling_damping >= 0) p.rolling_damping = pr.rolling_damping;
            }
    return p;
}

namespace {

template <class S>
concept ChecksValues = requires(const double* v) {
    { S::check_values(v) } -> std::convertible_to<std::string>;
};

// The first complaint of a slot's check_values about its values among `values` (the law values
// of a material or a pair), for the slots of Tuple that declare one and whose values are all given.
template <class Tuple, std::size_t K = 0>
std::string slot_value_error(const double* values) {
    if constexpr (K == std::tuple_size_v<Tuple>) {
        return {};
    } else {
        using S = std::tuple_element_t<K, Tuple>;
        if constexpr (ChecksValues<S>) {
            const double* own = values + law_value_offset<S>;
            const bool all = std::none_of(own, own + slot_parameters<S>().size(), [](double x) { return std::isnan(x); });
            if (all)
                if (auto err = S::check_values(own); !err.empty()) return err;
        }
        return slot_value_error<Tuple, K + 1>(values);
    }
}

}  // namespace

std::string validate(const MaterialDef& d) {
    if (!(d.youngs_modulus > 0) || !std::isfinite(d.youngs_modulus))
        return fmt::format("Young's modulus E must be a positive number of Pa, got {}", d.youngs_modulus);
    if (!(d.poisson_ratio > -1.0 && d.poisson_ratio < 0.5))
        return fmt::format("Poisson's ratio nu must lie in (-1, 0.5), got {}", d.poisson_ratio);
    if (!(d.shear_modulus >= 0) || !std::isfinite(d.shear_modulus))
        return fmt::format("shear modulus G must be >= 0 Pa (0 derives it from E and nu), got {}", d.shear_modulus);
    if (!(d.gamma_n >= 0) || !std::isfinite(d.gamma_n))
        return fmt::format("gamma_n must be >= 0 1/s, got {}", d.gamma_n);
    if (!(d.gamma_t >= 0) || !std::isfinite(d.gamma_t))
        return fmt::format("gamma_t must be >= 0 1/s, got {}", d.gamma_t);
    if (!(d.friction >= 0) || !std::isfinite(d.friction))
        return fmt::format("friction coefficient mu must be >= 0, got {}", d.friction);
    if (!(d.density >= 0) || !std::isfinite(d.density))
        return fmt::format("density must be >= 0 kg/m^3, got {}", d.density);
    const auto valid_e = [](double e) { return e > 0.0 && e <= 1.0; };
    if (d.restitution >= 0 || !(d.restitution < 0)) {
        if (!valid_e(d.restitution))
            return fmt::format("coefficient of restitution e must lie in (0, 1], got {}", d.restitution);
        if (d.gamma_n != 0.0) return "give either e or gamma_n, not both";
    }
    for (const auto* x : {&d.rolling_friction, &d.rolling_damping, &d.surface_energy})
        if (!(*x >= 0) || !std::isfinite(*x))
            return fmt::format("{} must be >= 0, got {}",
                               x == &d.rolling_friction  ? "rolling friction mu_r"
                               : x == &d.rolling_damping ? "rolling damping eta_r"
                                                         : "surface energy gamma (J/m^2)",
                               *x);
    for (const auto& pr : d.pair_restitution)
        for (double x : {pr.rolling_friction, pr.surface_energy, pr.friction, pr.gamma_n, pr.gamma_t, pr.rolling_damping})
            if (!(x >= -1 && std::isfinite(x)))  // -1: not given
                return fmt::format("mu, gamma_n, gamma_t, mu_r, rolling_damping and surface energy against '{}' must "
                                   "be >= 0, got {}", pr.partner, x);
    // the laws' own parameters, where given (NaN: not given)
    const auto check_law_values = [](const auto& values, const std::string& against) -> std::string {
        for (std::size_t k = 0; k < registered_parameters.size(); ++k) {
            const LawParameter& lp = registered_parameters[k].parameter;
            if (!std::isnan(values[k]) && !lp.contains(values[k]))
                return fmt::format("{}{} must lie in {}{}, {}] {}, got {}", lp.key, against, lp.lo_open ? "(" : "[",
                                   lp.lo, lp.hi, lp.unit, values[k]);
        }
        return {};
    };
    if (auto err = check_law_values(d.law_values, ""); !err.empty()) return err;
    for (const auto& pr : d.pair_restitution)
        if (auto err = check_law_values(pr.law_values, fmt::format(" against '{}'", pr.partner)); !err.empty())
            return err;
    // and each slot's own rule between its values (a slot's check_values), where all are given
    if (auto err = slot_value_error<RegisteredSlots>(d.law_values.data()); !err.empty()) return err;
    for (const auto& pr : d.pair_restitution)
        if (auto err = slot_value_error<RegisteredSlots>(pr.law_values.data()); !err.empty())
            return fmt::format("{} (against '{}')", err, pr.partner);
    for (const auto& pr : d.pair_restitution)
        if (pr.gamma_n >= 0 && !(pr.restitution < 0))
            return fmt::format("give either e or gamma_n against '{}', not both", pr.partner);
    for (const auto& pr : d.pair_restitution)
        if (!(pr.restitution < 0) && !valid_e(pr.restitution))
            return fmt::format("coefficient of restitution e against '{}' must lie in (0, 1], got {}", pr.partner,
                               pr.restitution);
    return {};
}

namespace {

// G given, or from isotropic elasticity
Material resolved(const MaterialDef& def) {
    return {def, def.shear_modulus > 0 ? def.shear_modulus : def.youngs_modulus / (2.0 * (1.0 + def.poisson_ratio))};
}

}  // namespace

int MaterialTable::add(const MaterialDef& def) {
    if (auto err = validate(def); !err.empty())
        throw std::invalid_argument(fmt::format("material '{}': {}", def.name, err));
    materials_.push_back(resolved(def));
    try {
        update_pairs();  // throws when a pair lacks a value the law needs
    } catch (...) {
        materials_.pop_back();
        update_pairs();
        throw;
    }
    return size() - 1;
}

void MaterialTable::replace(int i, const MaterialDef& def) {
    if (i < 0 || i >= size()) throw std::invalid_argument(fmt::format("no material {} (the table has {})", i, size()));
    Material& m = materials_[static_cast<size_t>(i)];
    if (def.name != m.def.name)
        throw std::invalid_argument(fmt::format("material '{}' cannot be renamed '{}'", m.def.name, def.name));
    if (auto err = validate(def); !err.empty())
        throw std::invalid_argument(fmt::format("material '{}': {}", def.name, err));
    if (def.density != m.def.density)
        throw std::invalid_argument(fmt::format("material '{}': density cannot change during a run ({} to {} kg/m^3): "
                                                "the particles' masses and inertias were set from it",
                                                def.name, m.def.density, def.density));
    const Material before = m;
    m = resolved(def);
    try {
        update_pairs();  // throws when the pairs' restitution no longer agrees
    } catch (...) {
        m = before;
        update_pairs();
        throw;
    }
}

void MaterialTable::set_stiffness_scale(double e_scale, double g_scale) {
    for (double s : {e_scale, g_scale})
        if (!(s > 0) || !std::isfinite(s))
            throw std::invalid_argument(fmt::format("stiffness scale must be positive, got {}", s));
    stiffness_scale_ = e_scale;
    shear_scale_ = g_scale;
    update_pairs();
}

void MaterialTable::set_law_parameters(const LawParameters& law) {
    const double k = law.tangential_stiffness_constant, f = law.tangential_stiffness_factor;
    if (!(k >= 0) || !std::isfinite(k) || !(f >= 0) || !std::isfinite(f))
        throw std::invalid_argument(fmt::format("tangential stiffness must be >= 0, got {} G* a + {} N/m", f, k));
    if (!(law.normal_force_floor <= 0))
        throw std::invalid_argument("the normal force floor must be 0 (clipped) or -inf (signed)");
    const double lever = law.lever.overlap_fraction;
    if (!(lever >= 0 && lever <= 0.5))
        throw std::invalid_argument(fmt::format("lever-arm overlap fraction must lie in [0, 0.5], got {}", lever));
    if (!(law.calibration_speed > 0) || !std::isfinite(law.calibration_speed))
        throw std::invalid_argument(fmt::format("the calibration speed must be positive, got {} m/s",
                                                law.calibration_speed));
    law_ = law;
    calibrated_.clear();  // the Hertz calibration depends on the calibration speed
    update_pairs();
}

namespace {

// The pair's e: its own value where either material names the other, else sqrt(e_a e_b); < 0
// when neither material gives one.
double pair_restitution(const Material& a, const Material& b) {
    double own = -1.0;
    for (const auto* m : {&a, &b})
        for (const auto& pr : m->def.pair_restitution)
            if (pr.restitution >= 0 && pr.partner == (m == &a ? b : a).def.name) {
                if (own >= 0 && own != pr.restitution)
                    throw std::invalid_argument(fmt::format("materials '{}' and '{}' give their pair two values of e: "
                                                            "{} and {}",
                                                            a.def.name, b.def.name, own, pr.restitution));
                own = pr.restitution;
            }
    if (own >= 0) return own;
    if (a.def.restitution < 0 || b.def.restitution < 0) return -1.0;
    return a.def.restitution == b.def.restitution ? a.def.restitution
                                                  : std::sqrt(a.def.restitution * b.def.restitution);
}

}  // namespace

// The pair's damping from its e, for the run's rule (LawParameters::restitution). Each rule is
// dimensionless in e, so it is solved once per pair; the Hertz calibration integrates an ODE.
void MaterialTable::apply_restitution(PairParams& p, const Material& a, const Material& b) {
    using R = LawParameters::Restitution;
    p.restitution = pair_restitution(a, b);
    if (law_.restitution == R::none) {
        if (a.def.restitution >= 0 || b.def.restitution >= 0 || a.def.gives_pair_restitution() ||
            b.def.gives_pair_restitution())
            throw std::invalid_argument(fmt::format(
                "material '{}' gives a coefficient of restitution e, but the run's law reads gamma_n "
                "(LawChoice::restitution_input is off)",
                a.def.restitution >= 0 || a.def.gives_pair_restitution() ? a.def.name : b.def.name));
        return;
    }
    if (p.restitution < 0) {
        const Material& missing = a.def.restitution < 0 ? a : b;
        throw std::invalid_argument(fmt::format(
            "material '{}' gives no coefficient of restitution e (and its pair with '{}' none either): {}", missing.def.name,
            (&missing == &a ? b : a).def.name,
            law_.restitution == R::tsuji ? "contact.damping = \"tsuji\" needs e for every pair"
                                         : "give e for every material, or gamma_n for every material"));
    }
    const bool clipped = law_.normal_force_floor == 0.0;
    const double e = p.restitution;
    const auto key = std::make_pair(e, static_cast<int>(law_.restitution) * 2 + (clipped ? 1 : 0));
    for (const auto& [k, alpha] : calibrated_)  // the Hertz calibration is worth remembering
        if (k == key) {
            p.damping_alpha = alpha;
            return;
        }
    double alpha = 0.0;
    switch (law_.restitution) {
        case R::hooke_scaled: alpha = 2.0 * hooke_damping_ratio(e, clipped); break;
        case R::tsuji: alpha = tsuji_alpha(e); break;
        case R::hertz_viscous:
            alpha = hertz_damping(e, clipped) * std::pow(law_.calibration_speed, 0.2);
            break;
        case R::none: break;
    }
    calibrated_.emplace_back(key, alpha);
    p.damping_alpha = alpha;
}

void MaterialTable::update_pairs() {
    const int n = size();
    pairs_.assign(static_cast<size_t>(n * n), PairParams{});
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            const Material &ma = materials_[static_cast<size_t>(a)], &mb = materials_[static_cast<size_t>(b)];
            PairParams p = mix(ma, mb);
            if (law_.shear_modulus_arithmetic) {
                // Yade's k_t = 4 G_avg / (2 - nu_avg) a is 8 G* a with this G* (the run's
                // tangential_stiffness then says 8, Mindlin's factor, to match it)
                const double g = 0.5 * (ma.shear_modulus + mb.shear_modulus);
                const double nu = 0.5 * (ma.def.poisson_ratio + mb.def.poisson_ratio);
                p.g_eff = g / (2.0 * (2.0 - nu));
            }
            if (law_.tangential_damping_from_normal) p.gamma_t = p.gamma_n;
            p.e_eff *= stiffness_scale_;
            p.g_eff *= shear_scale_;
            p.kt_factor = law_.tangential_stiffness_factor;
            // a constant spring is a stiffness like G*: the settling aid scales it the same way
            p.kt_constant = law_.tangential_stiffness_constant * shear_scale_;
            p.normal_force_floor = law_.normal_force_floor;
            for (std::size_t k = 0; k < registered_parameters.size(); ++k) {
                const RegisteredParameter& rp = registered_parameters[k];
                if (law_.required_values[k] && std::isnan(p.law_values[k]))
                    throw std::invalid_argument(fmt::format(
                        "materials '{}' and '{}' give their pair no {} ({}, {}), which the {} law reads: give it in "
                        "both materials, or in the pair's table",
                        ma.def.name, mb.def.name, rp.parameter.key, rp.parameter.meaning, rp.parameter.unit, rp.slot));
                if (rp.parameter.stiffness) p.law_values[k] *= stiffness_scale_;
            }
            apply_restitution(p, materials_[static_cast<size_t>(a)], materials_[static_cast<size_t>(b)]);
            pairs_[static_cast<size_t>(a * n + b)] = p;
        }
}

int MaterialTable::find(const std::string& name) const {
    for (int i = 0; i < size(); ++i)
        if (materials_[static_cast<size_t>(i)].def.name == name) return i;
    return -1;
}

}  // namespace demmat
