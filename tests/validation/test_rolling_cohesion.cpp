// Rolling resistance and cohesion (contact.rolling, contact.cohesion; docs/models.md), each
// against a closed form:
//  - a sphere rolling on a plane with rolling friction mu_r decelerates at 5/7 mu_r g (rigid
//    sphere, I = 2/5 m R^2, rolling without slip; the lever arm R makes it exact) and comes to
//    rest (exactly with the EPSD spring, to within one step's torque kick with the constant one);
//  - a rolling couple acts on both spheres, +M and -M: the total angular momentum of two spheres
//    in contact is conserved to round-off;
//  - the JKR law against Johnson's curve: no force approaching until touching, the jump to
//    -4/3 pi w R at h = 0, the tensile maximum -3/2 pi w R (the pull-off force), the rupture at
//    h_c = -3/4 (pi^2 w^2 R / E*^2)^(1/3) with -5/6 pi w R, w = 2 gamma;
//  - two JKR spheres settle at the zero-load overlap a0^2 / (3 R), a0^3 = 9 pi gamma R^2 / E*;
//    parted at a speed below the escape speed of the JKR well they stay bonded through the
//    stretched part of the curve (across neighbour-list rebuilds), above it they separate;
//  - two DMT spheres settle where Hertz balances 4 pi gamma R;
//  - checkpoints of the wider history records (EPSD spring, JKR state) continue bitwise, and
//    two threads repeat bitwise and agree with one to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "demmat/io/scenario.hpp"
#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

#include "memory_state.hpp"

using namespace demmat;

namespace {

constexpr double kG = 9.81;

MaterialDef grain(double youngs, double gamma_n, double mu, double mu_r = 0, double surface_energy = 0) {
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = youngs;
    m.poisson_ratio = 0.3;
    m.gamma_n = gamma_n;
    m.friction = mu;
    m.density = 2500.0;
    m.rolling_friction = mu_r;
    m.rolling_damping = 0.3;
    m.surface_energy = surface_energy;
    return m;
}

struct Rolled {
    double early, late;      // v at 0.2 and 0.7 of the analytic stopping time
    double stop_time;        // analytic v0 / (5/7 mu_r g)
    double final_speed, final_spin;
};

// A sphere of R = 1 cm rolling along x on the floor z = 0, started at its resting overlap.
Rolled roll(RollingModel model, double mu_r) {
    const double R = 0.01, v0 = 0.1;
    WorldConfig cfg;
    cfg.integrator = IntegratorKind::velocity_verlet;
    cfg.gravity = {0, 0, -kG};
    cfg.law.rolling = model;
    cfg.law.lever_arm = LeverArmRule::radius;
    MaterialTable probe;
    const auto def = grain(1e7, 40.0, 0.5, mu_r);
    probe.add(def);
    const double m = 2500.0 * 4.0 / 3.0 * M_PI * R * R * R;
    cfg.dt = hertz_collision_time(probe.pair(0, 0), R, m, 0.1) / 100.0;
    World w(cfg);
    const int mat = w.add_material(def);
    w.add_wall(WallDef::plane(0, 0, 1, 0, mat));
    // Hertz's resting overlap under m g (E* of a sphere on a wall of its own material)
    const double e_star = probe.pair(0, 0).e_eff;
    const double h = std::pow(m * kG / ((4.0 / 3.0) * e_star * std::sqrt(R)), 2.0 / 3.0);
    ParticleDef p;
    p.radius = R;
    p.material = mat;
    p.position = {0, 0, R - h};
    p.velocity = {v0, 0, 0};
    p.angular_velocity = {0, v0 / R, 0};  // rolling: v + w x (-R z) = 0
    w.add_particle(p);
    Rolled out;
    out.stop_time = v0 / (5.0 / 7.0 * mu_r * kG);
    const auto run_to = [&](double t) {
        while (w.time() < t) w.step();
    };
    run_to(0.2 * out.stop_time);
    out.early = w.particles().velocity[0].x;
    run_to(0.7 * out.stop_time);
    out.late = w.particles().velocity[0].x;
    run_to(out.stop_time + 1.0);
    out.final_speed = norm(w.particles().velocity[0]);
    out.final_spin = norm(w.particles().angular_velocity[0]);
    return out;
}

}  // namespace

// 5/7 mu_r g: the rolling torque mu_r R m g on I + m R^2 = 7/5 m R^2 about the contact point.
// Tolerance 1 %: the sphere's resting bounce and the tangential spring's loading at the start
// are damped out well before 0.2 of the stopping time, and the overlap (h / R ~ 1e-3) changes
// the load by the vertical dynamics only.
TEST(RollingResistance, SphereOnPlaneDeceleratesAtFiveSeventhsMuRG) {
    for (auto model : {RollingModel::constant, RollingModel::epsd}) {
        const double mu_r = 0.05;
        const Rolled r = roll(model, mu_r);
        const double measured = (r.early - r.late) / (0.5 * r.stop_time);
        const double expected = 5.0 / 7.0 * mu_r * kG;
        EXPECT_NEAR(measured / expected, 1.0, 0.01) << to_string(model);
        // at rest a second after the analytic stopping time: the EPSD spring holds it (its
        // rocking damped at eta_r = 0.3, e-folding in ~0.1 s); the constant torque flips each
        // step, kicking w by mu_r R m g dt / I about zero
        EXPECT_LT(r.final_speed, model == RollingModel::epsd ? 1e-6 : 1e-4) << to_string(model);
    }
}

TEST(RollingResistance, CouplesConserveAngularMomentum) {
    WorldConfig cfg;
    cfg.dt = 2e-6;
    cfg.integrator = IntegratorKind::velocity_verlet;
    for (auto model : {RollingModel::constant, RollingModel::epsd}) {
        cfg.law.rolling = model;
        World w(cfg);
        const int mat = w.add_material(grain(1e7, 20.0, 0.5, 0.2));
        ParticleDef a, b;
        a.radius = b.radius = 0.01;
        a.material = b.material = mat;
        a.position = {0, 0, 0};
        b.position = {0.0199, 0.0003, 0};  // overlapping: they push apart over the contact
        a.angular_velocity = {0, 30.0, 5.0};
        b.angular_velocity = {0, -10.0, 0};
        b.velocity = {-0.05, 0, 0.01};
        w.add_particle(a);
        w.add_particle(b);
        const auto momentum = [&] {
            const auto& p = w.particles();
            Vec3 l;
            for (std::size_t i = 0; i < p.size(); ++i)
                l += p.inertia[i] * p.angular_velocity[i] + p.mass[i] * cross(p.position[i], p.velocity[i]);
            return l;
        };
        const Vec3 before = momentum();
        const double spin_before = norm(w.particles().angular_velocity[0] - w.particles().angular_velocity[1]);
        std::size_t in_contact = 0;
        for (int k = 0; k < 3000; ++k) {
            w.step();
            in_contact += w.contact_stats().contacts();
        }
        ASSERT_GT(in_contact, 100u) << "the spheres never touched";
        const Vec3 after = momentum();
        EXPECT_LT(norm(after - before), 1e-12 * norm(before)) << to_string(model);
        // and the couple did act: the relative rolling spin fell
        EXPECT_LT(norm(w.particles().angular_velocity[0] - w.particles().angular_velocity[1]), 0.99 * spin_before);
    }
}

namespace {

using Jkr = ContactLaw<JkrNormal, ViscousNormalDamping, NoTangential>;

PairParams jkr_pair(double e_star, double gamma) {
    PairParams p;
    p.e_eff = e_star;
    p.surface_energy = gamma;
    return p;
}

ContactForce jkr_at(const PairParams& p, double r_eff, double h, Vec3* record) {
    ContactKinematics c{};
    c.normal = {0, 0, 1};
    c.overlap = h;
    c.r_eff = r_eff;
    c.m_eff = 1e-3;
    c.contact_radius = std::sqrt(r_eff * std::max(h, 0.0));
    return Jkr::evaluate(p, c, record, 1e-6);
}

}  // namespace

// The law on Johnson's curve, driven by the overlap (displacement control), in and out.
TEST(Cohesion, JkrFollowsJohnsonsCurveWithItsHysteresis) {
    const double e_star = 1e7, gamma = 0.05, R = 0.005, w = 2 * gamma;
    const PairParams p = jkr_pair(e_star, gamma);
    const double h_c = -0.75 * std::cbrt(M_PI * M_PI * w * w * R / (e_star * e_star));
    ASSERT_NEAR(JkrNormal::pulloff_separation(p, R), -h_c, 1e-15);
    const double a0 = std::cbrt(9.0 * M_PI * gamma * R * R / e_star), h0 = a0 * a0 / (3.0 * R);
    Vec3 record[Jkr::history_width] = {};
    const int n = 200000;
    const double h_lo = 2.0 * h_c, h_hi = 3.0 * h0;
    // approaching: nothing until touching, then the jump onto the curve
    double first = 0;
    bool touched = false;
    for (int k = 0; k <= n; ++k) {
        const double h = h_lo + (h_hi - h_lo) * k / n;
        const ContactForce f = jkr_at(p, R, h, record);
        if (h <= 0) {
            ASSERT_FALSE(f.touching) << "a JKR contact formed before touching, at h = " << h;
            continue;
        }
        ASSERT_TRUE(f.touching);
        if (!touched) first = f.normal;
        touched = true;
    }
    EXPECT_NEAR(first / (-4.0 / 3.0 * M_PI * w * R), 1.0, 1e-3);  // h = 0+: a^3 = 2 pi w R^2 / E*
    // zero load at h0, a0
    {
        Vec3 bonded[Jkr::history_width] = {{1, 0, 0}};
        EXPECT_NEAR(jkr_at(p, R, h0, bonded).normal / (w * R), 0.0, 1e-9);
    }
    // retracting: through the tensile maximum to the rupture at h_c
    double most_tensile = 0, last_force = 0, last_h = 0;
    for (int k = 0; k <= n; ++k) {
        const double h = h_hi - (h_hi - h_lo) * k / n;
        const ContactForce f = jkr_at(p, R, h, record);
        if (!f.touching) break;
        most_tensile = std::min(most_tensile, f.normal);
        last_force = f.normal;
        last_h = h;
    }
    const double step = (h_hi - h_lo) / n;
    EXPECT_NEAR(most_tensile / (-1.5 * M_PI * w * R), 1.0, 1e-6);  // the pull-off force, 3 pi gamma R
    EXPECT_NEAR(last_h, h_c, step * 1.01);
    // the force falls steeply near h_c (dF/dh is infinite there): within a few % of -5/6 pi w R
    EXPECT_NEAR(last_force / (-5.0 / 6.0 * M_PI * w * R), 1.0, 0.03);
    EXPECT_FALSE(jkr_at(p, R, h_c - step, record).touching);
    // once broken (the force pass clears the record) a stretched separation is no contact
    for (auto& v : record) v = Vec3{};
    EXPECT_FALSE(jkr_at(p, R, 0.5 * h_c, record).touching);
}

namespace {

struct Pair {
    std::unique_ptr<World> world;
    double r_eff, m_eff;
};

// Two spheres of R = 5 mm along x, touching, no gravity.
Pair cohesive_pair(CohesionModel model, double gamma, double gamma_n, double separating_speed, double skin) {
    WorldConfig cfg;
    cfg.integrator = IntegratorKind::velocity_verlet;
    cfg.law.cohesion = model;
    cfg.law.tangential = TangentialModel::none;
    cfg.skin = skin;
    const double R = 0.005, m = 2500.0 * 4.0 / 3.0 * M_PI * R * R * R;
    MaterialTable probe;
    probe.add(grain(1e7, gamma_n, 0.0, 0.0, gamma));
    cfg.dt = hertz_collision_time(probe.pair(0, 0), R / 2, m / 2, 0.05) / 200.0;
    auto w = std::make_unique<World>(cfg);
    const int mat = w->add_material(grain(1e7, gamma_n, 0.0, 0.0, gamma));
    ParticleDef a, b;
    a.radius = b.radius = R;
    a.material = b.material = mat;
    a.position = {0, 0, 0};
    b.position = {2 * R - 1e-9, 0, 0};
    a.velocity = {-0.5 * separating_speed, 0, 0};
    b.velocity = {0.5 * separating_speed, 0, 0};
    w->add_particle(a);
    w->add_particle(b);
    return {std::move(w), R / 2, m / 2};
}

double overlap(const World& w) {
    const auto& p = w.particles();
    return p.radius[0] + p.radius[1] - norm(p.position[1] - p.position[0]);
}

}  // namespace

TEST(Cohesion, JkrPairRestsAtTheZeroLoadOverlap) {
    const double gamma = 0.05, e_star = 1e7 / (2 * (1 - 0.09));
    Pair pair = cohesive_pair(CohesionModel::jkr, gamma, 200.0, 0.0, -1);
    for (int k = 0; k < 40000; ++k) pair.world->step();
    const double R = pair.r_eff, a0 = std::cbrt(9.0 * M_PI * gamma * R * R / e_star);
    EXPECT_NEAR(overlap(*pair.world) / (a0 * a0 / (3.0 * R)), 1.0, 1e-3);
    EXPECT_EQ(pair.world->contact_stats().contacts(), 1u);
}

TEST(Cohesion, DmtPairRestsWhereHertzBalancesTheAdhesion) {
    const double gamma = 0.05, e_star = 1e7 / (2 * (1 - 0.09));
    Pair pair = cohesive_pair(CohesionModel::dmt, gamma, 200.0, 0.0, -1);
    for (int k = 0; k < 40000; ++k) pair.world->step();
    const double R = pair.r_eff;
    // 4/3 E* R^(1/2) h^(3/2) = 4 pi gamma R
    const double h = std::pow(3.0 * M_PI * gamma * std::sqrt(R) / e_star, 2.0 / 3.0);
    EXPECT_NEAR(overlap(*pair.world) / h, 1.0, 1e-3);
}

// The escape speed of the JKR well: 1/2 m_ij v^2 = U(h_c) - U(h0) along the curve (no damping).
// Below it the pair stays bonded, stretched past touching (h < 0) on each swing; the skin is
// a hundredth of the pull-off separation, so the lists are rebuilt many times while the
// contact is stretched, and only their reach keeps it listed.
TEST(Cohesion, JkrPairStaysBondedBelowTheEscapeSpeedAndPartsAbove) {
    const double gamma = 0.05, e_star = 1e7 / (2 * (1 - 0.09)), R = 0.0025;
    const PairParams p = jkr_pair(e_star, gamma);
    const double a0 = std::cbrt(9.0 * M_PI * gamma * R * R / e_star), h0 = a0 * a0 / (3.0 * R);
    const double h_c = -JkrNormal::pulloff_separation(p, R);
    const double barrier = JkrNormal::energy(p, R, h_c) - JkrNormal::energy(p, R, h0);
    ASSERT_GT(barrier, 0.0);
    for (double factor : {0.9, 1.1}) {
        // started at rest at h0 with the escape speed scaled: start at the zero-load overlap
        Pair pair = cohesive_pair(CohesionModel::jkr, gamma, 0.0, 0.0, 0.01 * -h_c);
        const double v = factor * std::sqrt(2.0 * barrier / pair.m_eff);
        auto& ps = pair.world->particles();
        ps.position[1].x = 2 * 0.005 - h0;
        ps.velocity[0].x = -0.5 * v;
        ps.velocity[1].x = 0.5 * v;
        // the first swing touches: the contact exists from the start (h0 > 0)
        pair.world->state_changed();
        double most_stretched = 0;
        const std::size_t builds_before = pair.world->neighbor_search().builds();
        for (int k = 0; k < 60000; ++k) {
            pair.world->step();
            most_stretched = std::min(most_stretched, overlap(*pair.world));
        }
        if (factor < 1) {
            EXPECT_EQ(pair.world->contact_stats().contacts(), 1u) << "parted below the escape speed";
            EXPECT_LT(most_stretched, 0.0) << "the contact was never stretched past touching";
            EXPECT_GT(most_stretched, h_c);
            EXPECT_GT(pair.world->neighbor_search().builds() - builds_before, 10u);
        } else {
            EXPECT_EQ(pair.world->contact_stats().contacts(), 0u) << "still bonded above the escape speed";
            EXPECT_LT(overlap(*pair.world), 10 * h_c);
        }
    }
}

namespace {

std::string cohesive_box(const std::string& rolling, const std::string& cohesion) {
    return R"(
[simulation]
integrator = "verlet"
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
skin = 0.0002
duration = 1.0
[contact]
rolling = ")" + rolling + R"("
cohesion = ")" + cohesion + R"("
[materials.glass]
E = 1e7
nu = 0.3
gamma_n = 100.0
gamma_t = 50.0
mu = 0.5
mu_r = 0.1
rolling_damping = 0.3
surface_energy = 0.02
density = 2500.0
[[particles]]
kind = "lattice"
material = "glass"
region = { min = [0.0, 0.0, 0.0], max = [0.0368, 0.0368, 0.0368] }
radius = { distribution = "uniform", min = 0.0009, max = 0.001 }
spacing = 0.002
velocity_jitter = 0.3
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "glass"
[output]
energy_budget = true
)";
}

std::vector<unsigned char> state_bytes(const World& w) {
    return test_support::written_bytes([&](BinaryWriter& out) { w.save_state(out); });
}

}  // namespace

// A checkpoint taken mid-run continues bitwise, with records of 2 (EPSD) and 3 (JKR) vectors
// and the energy budget's integrals.
TEST(Cohesion, CheckpointsOfWiderHistoriesContinueBitwise) {
    struct Case {
        const char *rolling, *cohesion;
        int threads;
    };
    for (const auto& [rolling, cohesion, threads] :
         {Case{"epsd", "none", 1}, Case{"epsd", "jkr", 1}, Case{"constant", "dmt", 1}, Case{"epsd", "jkr", 2}}) {
        auto s = io::parse_scenario(cohesive_box(rolling, cohesion), "box.toml");
        s.world.threads = threads;
        auto whole = io::build_world(s);
        whole->run(80);
        const auto bytes = state_bytes(*whole);
        whole->run(80);
        auto again = io::build_world(s);
        BinaryReader in = test_support::bytes_reader(bytes);
        again->load_state(in);
        EXPECT_TRUE(in.done());
        again->run(80);
        EXPECT_GT(whole->contact_stats().pair_contacts, 1000u);
        EXPECT_NE(whole->energy_budget().dissipated(), 0.0);
        EXPECT_EQ(state_bytes(*again), state_bytes(*whole)) << rolling << " " << cohesion << " " << threads;
    }
}

// A material changed between steps (World::set_material, what a Python driver does) travels
// in the checkpoint: a world built afresh from the scenario and loaded continues bitwise, and
// differs from one that kept the scenario's material.
TEST(Cohesion, AMaterialChangedBetweenStepsIsKeptByTheCheckpoint) {
    for (int threads : {1, 2}) {
        auto s = io::parse_scenario(cohesive_box("epsd", "jkr"), "box.toml");
        s.world.threads = threads;
        auto whole = io::build_world(s), unchanged = io::build_world(s);
        whole->run(40);
        unchanged->run(40);
        MaterialDef glass = whole->materials()[0].def;
        glass.youngs_modulus *= 3;
        glass.friction = 0.2;
        glass.surface_energy = 0.05;
        // and a pair value of the newer kinds (mu, gamma_t: checkpoint flag 16)
        glass.pair_restitution.push_back({"glass"});
        glass.pair_restitution.back().friction = 0.15;
        glass.pair_restitution.back().gamma_t = 3.0;
        whole->set_material(0, glass);
        whole->run(40);
        unchanged->run(40);
        const auto bytes = state_bytes(*whole);
        whole->run(80);
        unchanged->run(80);
        auto again = io::build_world(s);
        BinaryReader in = test_support::bytes_reader(bytes);
        again->load_state(in);
        EXPECT_TRUE(in.done());
        EXPECT_EQ(again->materials()[0].def.youngs_modulus, glass.youngs_modulus);
        EXPECT_EQ(again->materials().pair(0, 0).surface_energy, 0.05);
        EXPECT_EQ(again->materials().pair(0, 0).friction, 0.15);
        EXPECT_EQ(again->materials().pair(0, 0).gamma_t, 3.0);
        again->run(80);
        EXPECT_EQ(state_bytes(*again), state_bytes(*whole)) << threads;
        EXPECT_NE(whole->particles().position, unchanged->particles().position) << "the change had no effect";
    }
}

TEST(Cohesion, ThreadsRepeatBitwiseAndAgreeWithOneToRoundOff) {
    const auto run = [](int threads) {
        auto s = io::parse_scenario(cohesive_box("epsd", "jkr"), "box.toml");
        s.world.threads = threads;
        auto w = io::build_world(s);
        EXPECT_GE(w->particles().size(), kParallelMinimum);
        w->run(60);
        return w->particles().position;
    };
    const auto a = run(2), b = run(2), one = run(1);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, norm(a[i] - one[i]));
    EXPECT_LT(worst, 1e-12);
}
