// The World as a whole: Newton's third law and angular momentum in the contact pass, energy
// conservation of an elastic box of particles, instability detection, input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

MaterialDef material(const std::string& name, double e, double nu, double rho, double gamma_n, double gamma_t,
                     double mu) {
    MaterialDef m;
    m.name = name;
    m.youngs_modulus = e;
    m.poisson_ratio = nu;
    m.density = rho;
    m.gamma_n = gamma_n;
    m.gamma_t = gamma_t;
    m.friction = mu;
    return m;
}

}  // namespace

// Two spheres of different radius and material in an oblique, spinning, damped, frictional
// contact, far from the origin. The pair force is computed once and added to one, subtracted
// from the other: F_ji = -F_ij bitwise. The torques T_i = d_ci x F, T_j = -d_cj x F with both
// arms ending at the contact point C give sum (x_i x F_i + T_i) = (x_i + d_ci - x_j - d_cj) x F = 0.
TEST(World, PairForcesAreEqualAndOppositeAndConserveAngularMomentum) {
    for (auto scheme : {IntegratorKind::velocity_verlet, IntegratorKind::gear5, IntegratorKind::taylor}) {
        SCOPED_TRACE(to_string(scheme));
        WorldConfig c;
        c.dt = 1e-6;
        c.integrator = scheme;
        World world(c);
        world.add_material(material("steel-ish", 1e7, 0.3, 2000, 50, 20, 0.5));
        world.add_material(material("rubber-ish", 5e6, 0.25, 1500, 30, 10, 0.3));
        const Vec3 xa{1.0, 2.0, 3.0}, dir = Vec3{0.3, -0.5, 0.8} / norm(Vec3{0.3, -0.5, 0.8});
        ParticleDef a, b;
        a.radius = 0.01;
        a.material = 0;
        a.position = xa;
        a.velocity = {0.1, -0.2, 0.05};
        a.angular_velocity = {10, -5, 3};
        b.radius = 0.015;
        b.material = 1;
        b.position = xa + (0.025 - 2e-4) * dir;  // overlap 2e-4 m
        b.velocity = {-0.3, 0.1, 0.2};
        b.angular_velocity = {-4, 8, 1};
        world.add_particle(a);
        world.add_particle(b);
        for (int s = 0; s < 200; ++s) {
            world.step();
            const ParticleStore& p = world.particles();
            ASSERT_EQ(world.contact_stats().pair_contacts, 1u);
            ASSERT_EQ(p.force[0].x, -p.force[1].x) << "step " << s;
            ASSERT_EQ(p.force[0].y, -p.force[1].y) << "step " << s;
            ASSERT_EQ(p.force[0].z, -p.force[1].z) << "step " << s;
            // Verlet alone leaves the positions where the forces were evaluated (Gear corrects
            // them afterwards, Taylor evaluates before it moves)
            if (scheme != IntegratorKind::velocity_verlet) continue;
            const Vec3 l = cross(p.position[0], p.force[0]) + p.torque[0] + cross(p.position[1], p.force[1]) + p.torque[1];
            // round-off scale: the largest term, |x| |F| with |x| = 3.7 m
            const double scale = norm(p.position[0]) * norm(p.force[0]);
            ASSERT_LT(norm(l), 1e-14 * scale) << "step " << s;
            // the tangential force is not negligible (|T_i| ~ R_i |F_t| > 1% of R_i |F|; measured
            // > 4.8%, the contact slides at 38 of the 200 steps and sticks at the rest): the
            // torques matter to the balance (measured |sum| / (|x| |F|) <= 2.8e-16)
            ASSERT_GT(norm(p.torque[0]), 0.01 * 0.01 * norm(p.force[0])) << "step " << s;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// An elastic box: 300 Hertz spheres (R = 8-12 mm, E = 1e7 Pa, rho = 1000), no damping, no
// friction, six plane walls, random velocities |v| <= 1 m/s, no gravity, dt = T_c/30 at 1 m/s.
// Total energy (kinetic + elastic) must stay constant.
//
// Tolerance: this 0.2 s run (5306 steps of 3.77e-5 s, T_c = 1.13 ms) measured a largest relative
// deviation (sampled every step) of 5.3e-5 with velocity Verlet and 2.5e-5 with Gear, over 2468
// and 2484 particle-particle and 803 and 810 wall collisions. The bound 3e-4 leaves a factor 5.7
// over the worse of them (the run is chaotic, so
// another compiler gives another trajectory with the same statistics); a broken scheme is far
// off: Taylor, first order, gains a factor 5.8 in energy over the same run, and even dt = T_c/10
// gives 5.3e-4 (Verlet) and 3.0e-3 (Gear).

namespace {

struct BoxRun {
    double max_deviation = 0;
    long pair_collisions = 0, wall_collisions = 0;
    double dt = 0;
};

BoxRun run_elastic_box(IntegratorKind scheme) {
    WorldConfig c;
    c.law.normal = NormalModel::hertz;
    c.law.tangential = TangentialModel::none;
    c.integrator = scheme;
    World world(c);
    world.add_material(material("grain", 1e7, 0.3, 1000, 0, 0, 0));
    const double edge = 0.2;
    for (int axis = 0; axis < 3; ++axis) {
        Vec3 n;
        if (axis == 0) n = {1, 0, 0};
        if (axis == 1) n = {0, 1, 0};
        if (axis == 2) n = {0, 0, 1};
        world.add_wall(WallDef::plane_through({0, 0, 0}, n));
        world.add_wall(WallDef::plane_through(edge * n, -n));
    }
    // 300 of the 512 sites of an 8^3 lattice of pitch 25 mm, jittered by +-1 mm: no overlaps
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<int> sites(512);
    for (int i = 0; i < 512; ++i) sites[i] = i;
    std::shuffle(sites.begin(), sites.end(), rng);
    const int n = 300;
    const double v_max = 1.0;
    for (int k = 0; k < n; ++k) {
        const int s = sites[k];
        ParticleDef p;
        p.radius = 0.008 + 0.004 * u(rng);
        const auto at = [&](int i) { return 0.0125 + 0.025 * i + 0.002 * (u(rng) - 0.5); };
        p.position = {at(s % 8), at((s / 8) % 8), at(s / 64)};
        Vec3 v;
        do v = {2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1};
        while (norm2(v) > 1);
        p.velocity = v_max * v;
        world.add_particle(p);
    }
    world.set_dt(advise_time_step(world, v_max).recommended());

    BoxRun out;
    out.dt = world.dt();
    const double e0 = world.energies().total();
    std::set<long> in_contact;
    std::vector<char> on_wall(static_cast<std::size_t>(n) * 6, 0);
    const long steps = static_cast<long>(0.2 / world.dt());
    for (long s = 0; s < steps; ++s) {
        world.step();
        // count collisions: pairs and particle-wall contacts that begin at this step
        const ParticleStore& p = world.particles();
        const PairList& list = world.neighbor_search().pairs();
        std::set<long> now;
        for (std::uint32_t i = 0; i < list.rows(); ++i)
            for (std::uint32_t e = list.row_begin(i); e < list.row_end(i); ++e) {
                const std::uint32_t j = list.partner(e);
                if (norm(p.position[i] - p.position[j]) < p.radius[i] + p.radius[j]) {
                    const long key = long(i) * n + j;
                    now.insert(key);
                    out.pair_collisions += !in_contact.count(key);
                }
            }
        in_contact.swap(now);
        for (int i = 0; i < n; ++i)
            for (int w = 0; w < 6; ++w) {
                const bool touching = world.walls()[w].proximity(p.position[i]).distance < p.radius[i];
                out.wall_collisions += touching && !on_wall[i * 6 + w];
                on_wall[i * 6 + w] = touching;
            }
        const EnergyReport e = world.energies();
        EXPECT_EQ(e.gravitational, 0.0);
        out.max_deviation = std::max(out.max_deviation, std::abs(e.total() - e0) / e0);
    }
    return out;
}

}  // namespace

class ElasticBox : public ::testing::TestWithParam<IntegratorKind> {};

TEST_P(ElasticBox, ConservesEnergyOverManyCollisions) {
    const BoxRun r = run_elastic_box(GetParam());
    RecordProperty("max_relative_energy_deviation", std::to_string(r.max_deviation));
    RecordProperty("pair_collisions", std::to_string(r.pair_collisions));
    RecordProperty("wall_collisions", std::to_string(r.wall_collisions));
    EXPECT_GT(r.pair_collisions, 1000);  // measured ~2470
    EXPECT_GT(r.wall_collisions, 400);   // measured ~800
    EXPECT_LT(r.max_deviation, 3e-4) << r.pair_collisions << " pair and " << r.wall_collisions
                                     << " wall collisions, dt = " << r.dt;
}

INSTANTIATE_TEST_SUITE_P(Integrators, ElasticBox,
                         ::testing::Values(IntegratorKind::velocity_verlet, IntegratorKind::gear5),
                         [](const auto& info) { return to_string(info.param); });

// ---------------------------------------------------------------------------------------------
// Instability

// A sphere (R = 0.01 m) falls at 1 m/s onto a floor from z = 0.05 with dt = 0.02 s: by Verlet's
// drift z = 0.03 after step 1, 0.01 (touching) after step 2, -0.01 after step 3, where the
// overlap is h = 0.02 m = 2 R, beyond max_overlap_ratio = 1: the run stops at step 3.
TEST(World, HugeTimeStepThrowsNamingTheStep) {
    WorldConfig c;
    c.dt = 0.02;
    c.integrator = IntegratorKind::velocity_verlet;
    World world(c);
    world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
    world.add_wall(WallDef::plane_through({0, 0, 0}, {0, 0, 1}));
    ParticleDef p;
    p.radius = 0.01;
    p.position = {0, 0, 0.05};
    p.velocity = {0, 0, -1};
    world.add_particle(p);
    try {
        world.run(100);
        FAIL() << "no SimulationUnstable";
    } catch (const SimulationUnstable& e) {
        const std::string what = e.what();
        EXPECT_EQ(world.step_count(), 3u);
        EXPECT_TRUE(contains(what, "at step 3 ")) << what;
        EXPECT_TRUE(contains(what, "overlap")) << what;
        EXPECT_TRUE(contains(what, "dt = 0.02")) << what;
    }
}

// The scan runs over blocks of components, one block per thread, in the integrator's passes
// (chunk by chunk; the positions in the predictor's for velocity Verlet, the rest in the
// corrector's): a NaN spin in the last chunk of the last block of a two-thread world (past
// kParallelMinimum), an infinite velocity in the first chunk, and a NaN position in the second
// block (slot 1624) are each found and named, with each integrator.
TEST(World, NonFiniteStateIsFoundInEveryThreadsBlock) {
    enum class Broken { spin, velocity, position };
    for (const IntegratorKind kind : {IntegratorKind::gear5, IntegratorKind::velocity_verlet, IntegratorKind::taylor})
    for (const Broken broken : {Broken::spin, Broken::velocity, Broken::position}) {
        WorldConfig c;
        c.dt = 1e-5;
        c.threads = 2;
        c.integrator = kind;
        World world(c);
        world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
        const std::size_t n = 2 * kParallelMinimum;
        for (std::size_t k = 0; k < n; ++k) {
            ParticleDef p;
            p.radius = 0.001;
            p.id = static_cast<ParticleId>(1000 + k);
            p.position = {0.003 * static_cast<double>(k % 40), 0.003 * static_cast<double>(k / 40), 0.0};
            world.add_particle(p);
        }
        world.run(2);
        const std::size_t slot = broken == Broken::spin ? n - 1 : broken == Broken::velocity ? 3 : n / 2 + 600;
        const ParticleId id = world.particles().id[slot];
        const double nan = std::numeric_limits<double>::quiet_NaN();
        if (broken == Broken::spin) world.particles().angular_velocity[slot].z = nan;
        if (broken == Broken::velocity) world.particles().velocity[slot].x = -std::numeric_limits<double>::infinity();
        if (broken == Broken::position) world.particles().position[slot].y = nan;
        world.state_changed();
        try {
            world.step();
            FAIL() << "no SimulationUnstable";
        } catch (const SimulationUnstable& e) {
            EXPECT_TRUE(contains(e.what(), "non-finite")) << e.what();
            EXPECT_TRUE(contains(e.what(), fmt::format("id {} ", id))) << e.what();
        }
    }
}

// Two particles at one point have no contact normal (eq 3 divides by the distance): the force
// pass cannot evaluate them, and the step used to go on with no force between them (0 contacts,
// no overlap stop). The list build records such a pair and the step stops with both ids, in
// serial and in a threaded build (the pair in the second thread's block), and with each
// integrator (Taylor evaluates before its step, the others after the predictor).
TEST(World, CoincidentParticlesStopTheRun) {
    for (const IntegratorKind kind : {IntegratorKind::gear5, IntegratorKind::velocity_verlet, IntegratorKind::taylor})
    for (const int threads : {1, 2}) {
        WorldConfig c;
        c.dt = 1e-5;
        c.threads = threads;
        c.integrator = kind;
        World world(c);
        world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
        const std::size_t n = 2 * kParallelMinimum;
        for (std::size_t k = 0; k < n; ++k) {
            ParticleDef p;
            p.radius = 0.001;
            p.id = static_cast<ParticleId>(1000 + k);
            p.position = {0.003 * static_cast<double>(k % 40), 0.003 * static_cast<double>(k / 40), 0.0};
            const std::size_t target = n / 2 + 100;  // in the second thread's block
            if (k == n - 1)
                p.position = {0.003 * static_cast<double>(target % 40), 0.003 * static_cast<double>(target / 40), 0.0};
            world.add_particle(p);
        }
        try {
            world.step();
            FAIL() << "no SimulationUnstable";
        } catch (const SimulationUnstable& e) {
            EXPECT_TRUE(contains(e.what(), "zero distance")) << e.what();
            EXPECT_TRUE(contains(e.what(), fmt::format("id {} and id {}", 1000 + n / 2 + 100, 1000 + n - 1)))
                << e.what();
        }
    }
}

// The skin rule's scan rides in the integrator's predictor pass, chunk by chunk (sim/step_passes.hpp,
// StepPasses): with one particle moving, in the first chunk, a middle chunk of the second block
// or the last chunk, on one and two threads and with each integrator, the lists are rebuilt
// exactly when that particle has used up half the skin since the last build (no walls: d_p +
// max(d_p, 0) > skin), at the positions the forces are evaluated at (after the predictor for
// Gear and Verlet, before the step for Taylor).
TEST(World, ListsAreRebuiltWhenAnyChunkHasUsedUpTheSkin) {
    const std::size_t n = 2 * kParallelMinimum;
    const double skin = 1e-4, speed = 0.37, dt = 1e-5;  // 3.7e-6 m a step: a build every 13-14 steps
    for (const IntegratorKind kind : {IntegratorKind::gear5, IntegratorKind::velocity_verlet, IntegratorKind::taylor})
        for (const int threads : {1, 2})
            for (const std::size_t mover : {std::size_t{3}, n / 2 + 700, n - 1}) {
                WorldConfig c;
                c.dt = dt;
                c.threads = threads;
                c.skin = skin;
                c.integrator = kind;
                World world(c);
                world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
                for (std::size_t k = 0; k < n; ++k) {
                    ParticleDef p;
                    p.radius = 0.001;
                    p.id = static_cast<ParticleId>(k);
                    p.position = {0.003 * static_cast<double>(k % 40), 0.003 * static_cast<double>(k / 40), 0.0};
                    if (k == mover) p.velocity = {0.0, speed, 0.0};  // a free flight, along a row's gap
                    world.add_particle(p);
                }
                world.run(1);
                std::size_t rebuilds = 0;
                for (int s = 0; s < 60; ++s) {
                    const std::size_t slot = static_cast<std::size_t>(world.find(static_cast<ParticleId>(mover)));
                    const Vec3 before = world.particles().position[slot];
                    const Vec3 built = world.neighbor_search().positions_at_build()[slot];
                    const std::size_t builds = world.neighbor_search().builds();
                    world.step();
                    const Vec3 at_force = kind == IntegratorKind::taylor ? before : world.particles().position[slot];
                    const double moved = std::sqrt(norm2(at_force - built));
                    const bool rebuilt = world.neighbor_search().builds() != builds;
                    const std::string where = fmt::format("{} threads {} mover {} step {}", to_string(kind), threads, mover, s);
                    EXPECT_EQ(rebuilt, 2.0 * moved > skin) << where << ": moved " << moved;
                    rebuilds += rebuilt;
                }
                EXPECT_GE(rebuilds, 4u) << to_string(kind) << " threads " << threads << " mover " << mover;
            }
}

// The vectorised scan itself (core/vec3.cpp, eight flags a pass and a tail): a NaN or an
// infinity of either sign at every position of ranges of every length up to 40 and of several
// starts is found; one just outside the range is not; the largest double and -0 are finite.
TEST(World, FiniteScanFindsABadComponentAnywhereInItsRange) {
    const double bad_values[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity()};
    std::vector<double> c(64, 1.5);
    c[7] = std::numeric_limits<double>::max();  // large but finite
    c[9] = -0.0;
    for (std::size_t begin : {0, 1, 5, 13}) {
        for (std::size_t end = begin; end <= begin + 40; ++end) {
            EXPECT_TRUE(all_finite(c.data(), begin, end)) << begin << ".." << end;
            for (const double bad : bad_values) {
                for (std::size_t k = begin; k < end; ++k) {
                    const double kept = c[k];
                    c[k] = bad;
                    EXPECT_FALSE(all_finite(c.data(), begin, end)) << bad << " at " << k << " in " << begin << ".." << end;
                    c[k] = kept;
                }
                if (begin > 0) {  // just before and just after the range
                    const double before = c[begin - 1], after = c[end];
                    c[begin - 1] = c[end] = bad;
                    EXPECT_TRUE(all_finite(c.data(), begin, end)) << begin << ".." << end;
                    c[begin - 1] = before, c[end] = after;
                }
            }
        }
    }
}

TEST(World, NonFiniteStateThrowsNamingStepAndParticle) {
    WorldConfig c;
    c.dt = 1e-5;
    World world(c);
    world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
    ParticleDef p;
    p.radius = 0.01;
    p.id = 77;
    world.add_particle(p);
    world.run(5);
    world.particles().velocity[0].x = std::numeric_limits<double>::infinity();
    world.state_changed();
    try {
        world.step();
        FAIL() << "no SimulationUnstable";
    } catch (const SimulationUnstable& e) {
        EXPECT_TRUE(contains(e.what(), "at step 6 ")) << e.what();
        EXPECT_TRUE(contains(e.what(), "id 77")) << e.what();
    }
}

// ---------------------------------------------------------------------------------------------
// Input checks

TEST(World, AddParticleRejectsBadInput) {
    WorldConfig c;
    World world(c);
    world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
    world.add_material(material("wallstuff", 2e11, 0.3, 0, 0, 0, 0.5));  // no density
    const auto rejects = [&](ParticleDef p, const std::string& word) {
        try {
            world.add_particle(p);
            ADD_FAILURE() << "accepted a particle that should be rejected for: " << word;
        } catch (const std::invalid_argument& e) {
            EXPECT_TRUE(contains(e.what(), word)) << e.what();
        }
    };
    ParticleDef good;
    good.radius = 0.01;
    for (double r : {0.0, -0.01, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
        ParticleDef p = good;
        p.radius = r;
        rejects(p, "radius");
    }
    for (int m : {-1, 2, 100}) {
        ParticleDef p = good;
        p.material = m;
        rejects(p, "material");
    }
    {
        ParticleDef p = good;
        p.material = 1;  // no density and no mass given
        rejects(p, "wallstuff");
    }
    {
        ParticleDef p = good;
        p.position.y = std::numeric_limits<double>::quiet_NaN();
        rejects(p, "finite");
    }
    EXPECT_EQ(world.particles().size(), 0u);

    // accepted: mass from density, or an explicit mass with a density-less material
    const ParticleId first = world.add_particle(good);
    EXPECT_NEAR(world.particles().mass[0], 2000 * 4.0 / 3.0 * M_PI * 1e-6, 1e-16);  // 8.37758e-3 kg
    EXPECT_NEAR(world.particles().inertia[0], 0.4 * 2000 * 4.0 / 3.0 * M_PI * 1e-6 * 1e-4, 1e-20);  // 2/5 m R^2
    ParticleDef explicit_mass = good;
    explicit_mass.material = 1;
    explicit_mass.mass = 0.5;
    const ParticleId second = world.add_particle(explicit_mass);
    EXPECT_NE(first, second);
    EXPECT_EQ(world.particles().mass[1], 0.5);
    // a used id is rejected
    ParticleDef dup = good;
    dup.id = second;
    rejects(dup, "id");
}

TEST(World, RejectsBadConfigAndWalls) {
    WorldConfig c;
    c.dt = 0;
    EXPECT_THROW(World{c}, std::invalid_argument);
    c.dt = -1e-5;
    EXPECT_THROW(World{c}, std::invalid_argument);
    c.dt = 1e-5;
    World world(c);
    EXPECT_THROW(world.add_wall(WallDef::plane(0, 0, 1, 0)), std::invalid_argument);  // no material yet
    world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
    EXPECT_THROW(world.add_wall(WallDef::plane(0, 0, 0, 0)), std::invalid_argument);  // zero normal
    EXPECT_EQ(world.add_wall(WallDef::plane(0, 0, 1, 0)), 0u);
    EXPECT_THROW(world.set_dt(0.0), std::invalid_argument);
}

// Free flight: without contacts or gravity a particle moves uniformly, with gravity it follows
// x0 + v0 t + g t^2 / 2 (both integrators are exact for constant acceleration).
TEST(World, FreeFlightUnderGravity) {
    for (auto scheme : {IntegratorKind::velocity_verlet, IntegratorKind::gear5}) {
        WorldConfig c;
        c.dt = 1e-3;
        c.gravity = {0, 0, -9.81};
        c.integrator = scheme;
        World world(c);
        world.add_material(material("grain", 1e7, 0.3, 2000, 0, 0, 0.5));
        ParticleDef p;
        p.radius = 0.01;
        p.velocity = {1.0, 0.0, 2.0};
        world.add_particle(p);
        world.run(500);
        const double t = 0.5;
        EXPECT_NEAR(world.time(), t, 1e-12);
        EXPECT_NEAR(world.particles().position[0].x, 1.0 * t, 1e-12) << to_string(scheme);
        EXPECT_NEAR(world.particles().position[0].z, 2.0 * t - 0.5 * 9.81 * t * t, 1e-12) << to_string(scheme);
        EXPECT_NEAR(world.particles().velocity[0].z, 2.0 - 9.81 * t, 1e-12) << to_string(scheme);
    }
}

namespace {

// A sphere of 1 cm radius of material 0 on the x axis, with the given id (-1: automatic).
ParticleDef particle(ParticleId id, double x) {
    ParticleDef d;
    d.id = id;
    d.radius = 0.01;
    d.material = 0;
    d.position = {x, 0.0, 0.0};
    return d;
}

}  // namespace

// Ids above every id so far are taken without a search (files number their particles in order);
// a repeated id must still be refused wherever it appears, and automatic ids continue above.
TEST(World, RepeatedParticleIdsAreRefusedInAnyOrder) {
    World world(WorldConfig{});
    world.add_material(material("grain", 1e7, 0.3, 2000, 50, 20, 0.5));
    EXPECT_EQ(world.add_particle(particle(7, 0.0)), 7);
    EXPECT_EQ(world.add_particle(particle(3, 0.1)), 3);
    EXPECT_EQ(world.add_particle(particle(9, 0.2)), 9);
    EXPECT_THROW(world.add_particle(particle(3, 0.3)), std::invalid_argument);
    EXPECT_THROW(world.add_particle(particle(9, 0.3)), std::invalid_argument);
    EXPECT_THROW(world.add_particle(particle(7, 0.3)), std::invalid_argument);
    EXPECT_EQ(world.add_particle(particle(-1, 0.4)), 10);  // automatic: above the highest
    EXPECT_EQ(world.particles().size(), 4u);
}

// A whole bed at once: ids in any order, automatic ids given as one by one would give them, and
// a repeated id (among the new ones, or with one already in the world) refuses the whole batch.
TEST(World, BedsAreAddedWholeOrNotAtAll) {
    World world(WorldConfig{});
    world.add_material(material("grain", 1e7, 0.3, 2000, 50, 20, 0.5));
    world.add_particles({particle(5, 0.0), particle(2, 0.1), particle(-1, 0.2), particle(9, 0.3), particle(-1, 0.4)});
    const std::vector<ParticleId> expected{5, 2, 6, 9, 10};
    EXPECT_EQ(world.particles().id, expected);
    EXPECT_NEAR(world.particles().mass[0], 2000 * 4.0 / 3.0 * M_PI * 1e-6, 1e-15);

    EXPECT_THROW(world.add_particles({particle(20, 1.0), particle(21, 1.1), particle(20, 1.2)}), std::invalid_argument);
    EXPECT_THROW(world.add_particles({particle(30, 1.0), particle(2, 1.1)}), std::invalid_argument);  // 2 is here
    ParticleDef bad = particle(40, 1.0);
    bad.radius = -1;
    EXPECT_THROW(world.add_particles({particle(41, 1.1), bad}), std::invalid_argument);
    EXPECT_EQ(world.particles().size(), 5u);  // nothing of the refused batches was added
    EXPECT_EQ(world.add_particle(particle(-1, 2.0)), 11);  // refused ids were not taken
}
