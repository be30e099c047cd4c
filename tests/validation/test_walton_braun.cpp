// Walton and Braun's hysteretic linear normal law (model/normal_walton_braun.hpp) against its
// closed forms: the force along a loading, unloading and reloading path, the restitution
// e = sqrt(k1 / k2) and the residual overlap h0 = h_max (1 - k1 / k2) of an impact on a wall and
// of two spheres, and the collision time the time-step rules take from it; and the scenario's
// keys and refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "demmat/io/scenario.hpp"
#include "demmat/model/law_choice.hpp"
#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

constexpr double kLoading = 2.0e4, kUnloading = 8.0e4;  // N/m: e = sqrt(1/4) = 0.5

using Law = ContactLaw<WaltonBraunNormal, ViscousNormalDamping, NoTangential>;

PairParams pair_of(double k1, double k2) {
    PairParams p;
    p.law_values[law_value_offset<WaltonBraunNormal>] = k1;
    p.law_values[law_value_offset<WaltonBraunNormal> + 1] = k2;
    return p;
}

ContactKinematics at(double h) {
    ContactKinematics c{};
    c.normal = {0, 0, 1};
    c.overlap = h;
    c.r_eff = 0.01;
    c.m_eff = 0.01;
    c.contact_radius = std::sqrt(0.01 * h);
    return c;
}

MaterialDef plastic(const std::string& name) {
    MaterialDef m;
    m.name = name;
    m.youngs_modulus = 1e7;
    m.density = 2500.0;
    m.law_values[law_value_offset<WaltonBraunNormal>] = kLoading;
    m.law_values[law_value_offset<WaltonBraunNormal> + 1] = kUnloading;
    return m;
}

struct Impact {
    double rebound_speed = 0;    // m/s, along the normal, after the contact
    double max_overlap = 0;      // m
    double residual_overlap = 0; // m, the overlap where the force first falls to zero
    double duration = 0;         // s, from touching to that zero force
};

// A sphere (R = 1 cm) at v0 onto a plane wall, or onto a like sphere coming the other way; no
// gravity, no dashpot, velocity Verlet at T_c / 4000.
Impact impact(bool on_wall, double v0) {
    const double R = 0.01, m = 2500.0 * 4.0 / 3.0 * M_PI * R * R * R;
    const double m_eff = on_wall ? m : 0.5 * m;
    const double tc = 0.5 * M_PI * (std::sqrt(m_eff / kLoading) + std::sqrt(m_eff / kUnloading));
    WorldConfig cfg;
    cfg.integrator = IntegratorKind::velocity_verlet;
    cfg.law.normal = NormalModel::walton_braun;
    cfg.law.tangential = TangentialModel::none;
    cfg.dt = tc / 4000.0;
    World w(cfg);
    const int mat = w.add_material(plastic("grain"));
    if (on_wall) w.add_wall(WallDef::plane(0, 0, 1, 0, mat));
    ParticleDef p;
    p.radius = R;
    p.material = mat;
    p.position = {0, 0, R + 1e-6};
    p.velocity = {0, 0, -v0};
    w.add_particle(p);
    if (!on_wall) {
        p.position = {0, 0, -R - 1e-6};
        p.velocity = {0, 0, v0};
        w.add_particle(p);
    }
    Impact out;
    double touched = -1;
    const auto overlap = [&] {
        const double z = w.particles().position[0].z;
        return on_wall ? R - z : 2.0 * R - (z - w.particles().position[1].z);
    };
    while (w.time() < 3.0 * tc) {
        w.step();
        const double h = overlap();
        if (h > 0 && touched < 0) touched = w.time();
        out.max_overlap = std::max(out.max_overlap, h);
        if (touched >= 0 && out.duration == 0 && h < out.max_overlap && w.particles().force[0].z == 0.0) {
            out.residual_overlap = h;
            out.duration = w.time() - touched;
        }
    }
    out.rebound_speed = w.particles().velocity[0].z;
    return out;
}

}  // namespace

// The path F(h) exactly: k1 h while loading, k2 (h - h0) below the largest overlap, 0 at and
// below h0, and k1 again beyond the largest overlap.
TEST(WaltonBraun, ForceFollowsTheLoadingAndUnloadingLines) {
    const PairParams p = pair_of(kLoading, kUnloading);
    Vec3 record[Law::history_width] = {};
    const auto force = [&](double h) { return Law::evaluate(p, at(h), record, 1e-6).normal; };
    EXPECT_EQ(force(1e-4), kLoading * 1e-4);
    EXPECT_EQ(force(2e-4), kLoading * 2e-4);
    EXPECT_EQ(record[Law::state_slot].x, 2e-4) << "h_max, the state";
    const double h0 = 2e-4 * (1.0 - kLoading / kUnloading);
    EXPECT_EQ(force(1.8e-4), kUnloading * (1.8e-4 - h0));
    EXPECT_EQ(force(h0), 0.0);
    EXPECT_EQ(force(0.5 * h0), 0.0) << "the dent: no force, and no pull";
    EXPECT_EQ(force(1.9e-4), kUnloading * (1.9e-4 - h0)) << "reloading on the unloading line";
    EXPECT_EQ(force(3e-4), kLoading * 3e-4) << "beyond h_max: loading again";
    EXPECT_EQ(record[Law::state_slot].x, 3e-4);
    EXPECT_EQ(Law::history_width, 3u) << "the state at slot 2, as JKR's";
}

// An impact at v0 rebounds with e = sqrt(k1 / k2) = 0.5, after a largest overlap
// v0 sqrt(m* / k1), leaves the residual overlap h_max (1 - k1 / k2) where the force falls to
// zero, and takes T_c = pi / 2 (sqrt(m* / k1) + sqrt(m* / k2)) to get there (the time-step
// rules' estimate). Tolerance 0.2 %: velocity Verlet at T_c / 4000 has errors of order
// dt / T_c = 2.5e-4 at the two kinks of the force (touching and the turn at h_max), the zero
// force is seen at the step after it, and the spheres start 1 um apart.
TEST(WaltonBraun, ImpactReboundsWithTheRestitutionAndLeavesTheDent) {
    const double e = std::sqrt(kLoading / kUnloading), v0 = 0.5;
    for (bool on_wall : {true, false}) {
        SCOPED_TRACE(on_wall ? "sphere on a wall" : "two spheres");
        const double R = 0.01, m = 2500.0 * 4.0 / 3.0 * M_PI * R * R * R;
        const double m_eff = on_wall ? m : 0.5 * m;
        const Impact r = impact(on_wall, v0);
        const double closing = on_wall ? v0 : 2.0 * v0;  // the closing speed
        const double h_max_closed = closing * std::sqrt(m_eff / kLoading);
        EXPECT_NEAR(r.rebound_speed, e * v0, 2e-3 * e * v0);
        EXPECT_NEAR(r.max_overlap, h_max_closed, 2e-3 * h_max_closed);
        EXPECT_NEAR(r.residual_overlap, h_max_closed * (1.0 - kLoading / kUnloading), 2e-3 * h_max_closed);
        const double tc = 0.5 * M_PI * (std::sqrt(m_eff / kLoading) + std::sqrt(m_eff / kUnloading));
        EXPECT_NEAR(r.duration, tc, 2e-3 * tc);
        PairParams p = pair_of(kLoading, kUnloading);
        EXPECT_EQ(WaltonBraunNormal::collision_time(p, 0.0, m_eff, v0), tc);
    }
}

// The scenario: contact.normal = "walton_braun" with k_loading and k_unloading per material (a
// pair's own in its table), `check`'s T_c, and the refusals: a missing k, k2 < k1, e in the
// materials, Tsuji's damping, the energy budget.
TEST(WaltonBraun, ScenarioKeysAndRefusals) {
    const std::string base = R"(
[simulation]
dt = 1e-6
duration = 1e-5
[contact]
normal = "walton_braun"
tangential = "none"
[materials.grain]
E = 1e7
density = 2500.0
k_loading = 2e4
k_unloading = 8e4
[[particles]]
kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.02]]
radius = 0.01
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
)";
    const io::Scenario s = io::parse_scenario(base, "wb", {}, {}, Comm());
    EXPECT_EQ(s.world.law.normal, NormalModel::walton_braun);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].law_values[law_value_offset<WaltonBraunNormal>], 2e4);
    EXPECT_NE(describe(s.world.law).find("walton_braun normal"), std::string::npos);
    const auto refused = [&](const std::vector<std::string>& overrides, const std::string& text,
                             const std::string& expected) {
        try {
            io::build_world(io::parse_scenario(text, "wb", overrides, {}, Comm()));
            ADD_FAILURE() << "accepted; expected: " << expected;
        } catch (const std::exception& e) {
            EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
    };
    std::string missing = base;
    missing.erase(missing.find("k_unloading = 8e4\n"), std::string("k_unloading = 8e4\n").size());
    refused({}, missing, "no k_unloading");
    refused({"materials.grain.k_unloading=1e4"}, base, "k_unloading must be >= k_loading");
    refused({"materials.grain.k_loading=-1"}, base, "k_loading");
    refused({"contact.damping=tsuji"}, base, "walton_braun");
    refused({"output.energy_budget=true"}, base, "energy budget");
    std::string with_e = base;
    with_e.replace(with_e.find("density = 2500.0"), 16, "density = 2500.0\ne = 0.5");
    refused({}, with_e, "walton_braun");
}
