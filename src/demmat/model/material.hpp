#pragma once
// Materials and the effective (pair) parameters of a contact between two of them.
//
// Mixing rules:
//  - normal stiffness factor, eq 19:  E* = E_i E_j / (E_i (1 - nu_j^2) + E_j (1 - nu_i^2))
//  - tangential stiffness factor, eq 26: G* = G_i G_j / (G_i (2 - nu_j) + G_j (2 - nu_i))
//  - gamma_n, gamma_t, mu: the paper gives one value per material and is silent on pairs of
//    different materials; we take the geometric mean (as LAMMPS pair granular does), so a pair
//    of identical materials keeps its own value and a frictionless partner gives no friction.
// G may be given; when it is not (G <= 0 in the definition) it follows from isotropic
// elasticity, G = E / (2 (1 + nu)).
#include <string>
#include <vector>

namespace demmat {

struct MaterialDef {
    std::string name;
    double youngs_modulus = 0.0;     // E, Pa
    double poisson_ratio = 0.3;      // nu, -
    double shear_modulus = 0.0;      // G, Pa; <= 0 means derive from E and nu
    double gamma_n = 0.0;            // normal damping coefficient, 1/s (eq 21)
    double gamma_t = 0.0;            // tangential damping coefficient, 1/s (eq 27)
    double friction = 0.0;           // mu, Coulomb friction coefficient (eq 24)
    double density = 0.0;            // kg/m^3 (may be 0 for wall materials)
};

struct Material {
    MaterialDef def;
    double shear_modulus = 0.0;  // resolved G
};

// Effective parameters of one material pair, computed once when the material table changes.
struct PairParams {
    double e_eff = 0.0;    // E* of eq 19, Pa
    double g_eff = 0.0;    // G* of eq 26, Pa
    double gamma_n = 0.0;  // 1/s
    double gamma_t = 0.0;  // 1/s
    double friction = 0.0;
};

PairParams mix(const Material& a, const Material& b);

// Validates a definition; returns an empty string when it is physical, else what is wrong.
std::string validate(const MaterialDef& def);

class MaterialTable {
public:
    // Adds a material and returns its index; throws std::invalid_argument if it is not physical.
    int add(const MaterialDef& def);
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

private:
    void update_pairs();

    double stiffness_scale_ = 1.0, shear_scale_ = 1.0;
    std::vector<Material> materials_;
    std::vector<PairParams> pairs_;  // size() x size(), symmetric
};

}  // namespace demmat
