#pragma once
// Materials and the effective (pair) parameters of a contact between two of them.
//
// Mixing rules:
//  - normal stiffness factor, eq 19:  E* = E_i E_j / (E_i (1 - nu_j^2) + E_j (1 - nu_i^2))
//  - tangential stiffness factor, eq 26: G* = G_i G_j / (G_i (2 - nu_j) + G_j (2 - nu_i))
//  - gamma_n, gamma_t, mu: the paper gives one value per material and is silent on pairs of
//    different materials; we take the geometric mean (as LAMMPS pair granular does), so a pair
//    of identical materials keeps its own value and a frictionless partner gives no friction.
//  - restitution e (given instead of gamma_n, docs/models.md "Restitution input"): a pair's own
//    value where one of its materials names the other in `pair_restitution` (with e), else the geometric
//    mean sqrt(e_i e_j) of the two materials' e (a pair of like materials keeps its e, the
//    rule is symmetric, and a perfectly elastic partner with e = 1 gives the other's sqrt).
//    The damping the run's law derives from it is set per pair (update_pairs, restitution.hpp).
//  - rolling friction mu_r, rolling damping eta_r and surface energy gamma (not in the paper):
//    the geometric mean, as for mu (LAMMPS mixes its rolling coefficients and `cohesion` so).
//  - every mixed value (gamma_n, gamma_t, mu, e, mu_r, eta_r, gamma) may be given for a pair
//    instead, where one material names the other in its pairs ([materials.A.pairs.B]): a
//    grain-wall friction unlike the grains' own, as silo and drum benchmarks specify.
// G may be given; when it is not (G <= 0 in the definition) it follows from isotropic
// elasticity, G = E / (2 (1 + nu)).
#include <array>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "demmat/model/lever_arm.hpp"

namespace demmat {

// Room for the values of the parameters the laws' slots declare beyond the named ones
// (slot.hpp, LawParameter): the registry checks that its slots' parameters fit.
inline constexpr std::size_t kLawValueCapacity = 4;
inline constexpr std::array<double, kLawValueCapacity> unset_law_values() {
    std::array<double, kLawValueCapacity> a{};
    a.fill(std::numeric_limits<double>::quiet_NaN());
    return a;
}

struct MaterialDef {
    std::string name;
    double youngs_modulus = 0.0;     // E, Pa
    double poisson_ratio = 0.3;      // nu, -
    double shear_modulus = 0.0;      // G, Pa; <= 0 means derive from E and nu
    double gamma_n = 0.0;            // normal damping coefficient, 1/s (eq 21)
    double gamma_t = 0.0;            // tangential damping coefficient, 1/s (eq 27)
    double friction = 0.0;           // mu, Coulomb friction coefficient (eq 24)
    double density = 0.0;            // kg/m^3 (may be 0 for wall materials)
    // coefficient of restitution of a normal impact on the same material, (0, 1]; < 0: not
    // given (gamma_n is used). Given, it replaces gamma_n (which must then be 0).
    double restitution = -1.0;
    // coefficient of rolling friction mu_r (contact.rolling), -; rolling damping ratio eta_r
    // of the epsd rolling model, -; surface energy gamma of a cohesive law (contact.cohesion),
    // J/m^2 (work of adhesion w = 2 gamma)
    double rolling_friction = 0.0;
    double rolling_damping = 0.0;
    double surface_energy = 0.0;
    // values against a named partner material ([materials.A.pairs.B]), overriding the mixing
    // rule for that pair; < 0: not given
    struct PairRestitution {
        std::string partner;
        double restitution = -1.0;
        double rolling_friction = -1.0;
        double surface_energy = -1.0;
        double friction = -1.0;         // mu
        double gamma_n = -1.0;          // 1/s
        double gamma_t = -1.0;          // 1/s
        double rolling_damping = -1.0;  // eta_r
        std::array<double, kLawValueCapacity> law_values = unset_law_values();  // NaN: not given
    };
    std::vector<PairRestitution> pair_restitution;
    // the values of the laws' own parameters (LawParameter, slot.hpp), at the places the
    // registry (law_registry.hpp) gives them; NaN: not given (the parameter's default). A pair's
    // own value, where it gives one, is in its PairRestitution::law_values.
    std::array<double, kLawValueCapacity> law_values = unset_law_values();
    bool gives_pair_restitution() const {
        for (const auto& pr : pair_restitution)
            if (pr.restitution >= 0) return true;
        return false;
    }
};

struct Material {
    MaterialDef def;
    double shear_modulus = 0.0;  // resolved G
};

// The numbers a run's law choice sets (LawChoice, law_choice.hpp: law_parameters()), the same
// for every pair. Choices that are only a different number are kept out of the law's type, so
// they cost no instantiation of the force loop; each default is the paper's, and with it the
// arithmetic is the paper's to the last bit (x * 0.5, x + 0.0 and max(x, -inf) are exact).
struct LawParameters {
    // k_t = tangential_stiffness_factor G* a + tangential_stiffness_constant (a = sqrt(R h)):
    // 16/3 and 0 is Kohring's form of Mindlin (eq 26), 8 and 0 Mindlin's (LAMMPS `mindlin`),
    // 0 and k a constant spring of k N/m (LAMMPS `linear_history`).
    double tangential_stiffness_factor = 16.0 / 3.0;
    double tangential_stiffness_constant = 0.0;  // N/m
    // F_n = max(F_n, normal_force_floor): -inf keeps the paper's signed force (the dashpot may
    // pull near separation), 0 clips it (no attraction, LAMMPS `limit_damping`).
    double normal_force_floor = -std::numeric_limits<double>::infinity();
    // the torque's lever arm, R - lever.overlap_fraction h: 0.5 is eq 5, 0 the radius
    LeverArm lever;
    // How a pair's restitution e becomes its damping (restitution.hpp); `none` reads gamma_n.
    //  - hooke_scaled: Hooke's law, damping_alpha = 2 zeta(e) in TsujiNormalDamping's form, which
    //    is -gamma_n m_ij v_n with gamma_n = 2 zeta sqrt(k_n / m_ij) per contact (exact e for any
    //    pair of particles; the signed or clipped closed form as normal_force_floor says);
    //  - hertz_viscous: the paper's constant gamma_n, calibrated per contact so that an impact
    //    at calibration_speed rebounds with e (damping_viscous_calibrated.hpp);
    //  - tsuji: damping_alpha = tsuji_alpha(e) (contact.damping = "tsuji").
    enum class Restitution { none, hooke_scaled, hertz_viscous, tsuji };
    Restitution restitution = Restitution::none;
    double calibration_speed = 1.0;  // m/s, for hertz_viscous
    // the laws' own parameters (slot.hpp) this run's law reads and that have no default: every
    // pair must have them (registry order, law_registry.hpp)
    std::array<bool, kLawValueCapacity> required_values{};
    // every pair's gamma_t = its gamma_n (c_t = c_n), and G* from arithmetic means (LawChoice)
    bool tangential_damping_from_normal = false;
    bool shear_modulus_arithmetic = false;
};

// Effective parameters of one material pair, computed once when the material table changes.
struct PairParams {
    double e_eff = 0.0;    // E* of eq 19, Pa
    double g_eff = 0.0;    // G* of eq 26, Pa
    double gamma_n = 0.0;  // 1/s
    double gamma_t = 0.0;  // 1/s
    double friction = 0.0;
    // from LawParameters (the run's law choice), copied into every pair so that the law reads
    // them with the pair's other values
    double kt_factor = 16.0 / 3.0;
    double kt_constant = 0.0;  // N/m
    double normal_force_floor = -std::numeric_limits<double>::infinity();
    // the pair's coefficient of restitution (< 0: not given) and the dimensionless damping the
    // law derives from it (LawParameters::restitution): alpha of TsujiNormalDamping, or for
    // Hertz with a constant gamma_n the g of restitution.hpp (gamma_n = g / T per contact)
    double restitution = -1.0;
    double damping_alpha = 0.0;
    // rolling resistance (rolling_resistance.hpp) and cohesion (normal_cohesive.hpp)
    double rolling_friction = 0.0;  // mu_r
    double rolling_damping = 0.0;   // eta_r
    double surface_energy = 0.0;    // gamma, J/m^2
    // the pair's values of the laws' own parameters (MaterialDef::law_values), mixed
    std::array<double, kLawValueCapacity> law_values{};
};

PairParams mix(const Material& a, const Material& b);

// Validates a definition; returns an empty string when it is physical, else what is wrong.
std::string validate(const MaterialDef& def);

class MaterialTable {
public:
    // Adds a material and returns its index; throws std::invalid_argument if it is not physical.
    int add(const MaterialDef& def);
    // Replaces material i's definition between steps (a driver changing E, mu, ... mid-run);
    // all or nothing: throws std::invalid_argument, the table unchanged, if the definition is
    // not physical, renames the material (pairs name their partners) or changes its density
    // (the particles' masses were set from it when they were made).
    void replace(int i, const MaterialDef& def);
    int size() const { return static_cast<int>(materials_.size()); }
    const Material& operator[](int i) const { return materials_[static_cast<size_t>(i)]; }
    const PairParams& pair(int a, int b) const { return pairs_[static_cast<size_t>(a * size() + b)]; }

    // The pair table as a pointer and its row length, for the force loop (see PairList::View).
    struct PairView {
        const PairParams* pairs;
        std::size_t count;
        const PairParams& operator()(int a, int b) const {
            return pairs[static_cast<std::size_t>(a) * count + static_cast<std::size_t>(b)];
        }
    };
    PairView pair_view() const { return {pairs_.data(), materials_.size()}; }
    int find(const std::string& name) const;  // -1 when absent

    // Scales every pair's E* and G* (a settling aid: a bed is poured soft and stiffened
    // gradually). 1 is the materials as defined.
    void set_stiffness_scale(double scale) { set_stiffness_scale(scale, scale); }
    void set_stiffness_scale(double e_scale, double g_scale);
    double stiffness_scale() const { return stiffness_scale_; }
    double shear_stiffness_scale() const { return shear_scale_; }

    // The run's law parameters (set once, by the World, from its LawChoice). The lever-arm
    // rule lives here too although it is geometry, not a pair value: the force loop reads
    // this table and nothing else of the law at run time.
    void set_law_parameters(const LawParameters& law);
    const LawParameters& law_parameters() const { return law_; }
    LeverArm lever_arm() const { return law_.lever; }

private:
    void update_pairs();
    void apply_restitution(PairParams& p, const Material& a, const Material& b);

    double stiffness_scale_ = 1.0, shear_scale_ = 1.0;
    LawParameters law_;
    std::vector<Material> materials_;
    std::vector<PairParams> pairs_;  // size() x size(), symmetric
    // damping numbers already derived, by (e, rule): the Hertz calibration solves an ODE some
    // fifty times, and update_pairs runs at every material added and stiffness scale set
    std::vector<std::pair<std::pair<double, int>, double>> calibrated_;
};

}  // namespace demmat
