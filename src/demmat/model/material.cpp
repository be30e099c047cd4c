#include "demmat/model/material.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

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
    return p;
}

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
    return {};
}

int MaterialTable::add(const MaterialDef& def) {
    if (auto err = validate(def); !err.empty())
        throw std::invalid_argument(fmt::format("material '{}': {}", def.name, err));
    Material m{def, def.shear_modulus > 0 ? def.shear_modulus
                                          : def.youngs_modulus / (2.0 * (1.0 + def.poisson_ratio))};
    materials_.push_back(m);
    update_pairs();
    return size() - 1;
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
    law_ = law;
    update_pairs();
}

void MaterialTable::update_pairs() {
    const int n = size();
    pairs_.assign(static_cast<size_t>(n * n), PairParams{});
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            PairParams p = mix(materials_[static_cast<size_t>(a)], materials_[static_cast<size_t>(b)]);
            p.e_eff *= stiffness_scale_;
            p.g_eff *= shear_scale_;
            p.kt_factor = law_.tangential_stiffness_factor;
            // a constant spring is a stiffness like G*: the settling aid scales it the same way
            p.kt_constant = law_.tangential_stiffness_constant * shear_scale_;
            p.normal_force_floor = law_.normal_force_floor;
            pairs_[static_cast<size_t>(a * n + b)] = p;
        }
}

int MaterialTable::find(const std::string& name) const {
    for (int i = 0; i < size(); ++i)
        if (materials_[static_cast<size_t>(i)].def.name == name) return i;
    return -1;
}

}  // namespace demmat
