// Time-step helpers (section 3.4, eq 42): critical step, collision times, Rayleigh step, the
// advice for a world and the warning.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <string>

#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

PairParams pair(double e_eff, double gamma_n = 0.0) {
    PairParams p;
    p.e_eff = e_eff;
    p.gamma_n = gamma_n;
    return p;
}

// Hertz collision of two bodies of reduced mass m meeting at speed v, integrated with RK4:
// m h'' = -4/3 E* sqrt(R) h^1.5 from h = 0, h' = v, until h returns to 0. Returns the contact
// time and sets the largest overlap.
double integrate_hertz_collision(double e_eff, double r_eff, double m_eff, double v, double& h_max) {
    const double k = (4.0 / 3.0) * e_eff * std::sqrt(r_eff) / m_eff;
    const auto acc = [&](double h) { return h > 0 ? -k * h * std::sqrt(h) : 0.0; };
    // step: h_s / v / 2e5 with the overlap scale h_s = (v^2 / k)^(2/5); the contact lasts about
    // 3.2 h_s / v, so some 6e5 RK4 steps
    const double dt = std::pow(v * v / k, 0.4) / v / 2e5;
    double h = 0, u = v, t = 0;
    h_max = 0;
    for (;;) {
        const double k1h = u, k1u = acc(h);
        const double k2h = u + 0.5 * dt * k1u, k2u = acc(h + 0.5 * dt * k1h);
        const double k3h = u + 0.5 * dt * k2u, k3u = acc(h + 0.5 * dt * k2h);
        const double k4h = u + dt * k3u, k4u = acc(h + dt * k3h);
        const double h1 = h + dt / 6 * (k1h + 2 * k2h + 2 * k3h + k4h);
        const double u1 = u + dt / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
        h_max = std::max(h_max, h1);
        if (h1 <= 0 && t > 0) return t + dt * h / (h - h1);  // crossing, linearly interpolated
        h = h1;
        u = u1;
        t += dt;
    }
}

}  // namespace

// eq 42: dt_c = 2 sqrt(m / k)
TEST(TimeStep, CundallStrackStep) {
    EXPECT_DOUBLE_EQ(cundall_strack_step(2.0, 8.0), 1.0);     // 2 sqrt(1/4)
    EXPECT_DOUBLE_EQ(cundall_strack_step(1e-2, 1e4), 2e-3);  // 2 sqrt(1e-6)
}

// Linear spring-dashpot: T_c = pi / sqrt(k/m - gamma^2/4), k = 4/3 E* R.
TEST(TimeStep, HookeCollisionTime) {
    // E* = 3e4, R = 0.05 -> k = 4/3 * 3e4 * 0.05 = 2000 N/m; m = 10 kg -> k/m = 200 1/s^2
    // gamma_n = 10 1/s -> gamma^2/4 = 25: T_c = pi / sqrt(175) = 0.2374820823 s
    EXPECT_LT(rel(hooke_collision_time(pair(3e4, 10.0), 0.05, 10.0), 0.2374820823447452), 1e-14);
    // undamped, or with damping switched off: pi / sqrt(200) = 0.2221441469 s
    EXPECT_LT(rel(hooke_collision_time(pair(3e4, 0.0), 0.05, 10.0), 0.2221441469079183), 1e-14);
    EXPECT_LT(rel(hooke_collision_time(pair(3e4, 10.0), 0.05, 10.0, false), 0.2221441469079183), 1e-14);
    // overdamped (gamma/2 > omega_0 = 14.142): no rebound, infinite collision time
    EXPECT_EQ(hooke_collision_time(pair(3e4, 2 * std::sqrt(200.0) + 1), 0.05, 10.0),
              std::numeric_limits<double>::infinity());
    // collision_time dispatches on the law
    EXPECT_EQ(collision_time(NormalModel::hooke, pair(3e4, 10.0), 0.05, 10.0, 123.0),
              hooke_collision_time(pair(3e4, 10.0), 0.05, 10.0));
}

// Hertz: h_max = (15 m v^2 / (16 E* sqrt R))^(2/5), T_c = 2.9432 h_max / v.
TEST(TimeStep, HertzCollisionTimeFormula) {
    // E* = 1e6 Pa, R = 0.01 m, m = 0.005 kg, v = 0.5 m/s:
    // h_max = (15 * 0.005 * 0.25 / (16 * 1e6 * 0.1))^0.4 = (1.171875e-8)^0.4 = 6.7228360e-4 m
    const PairParams p = pair(1e6);
    EXPECT_LT(rel(hertz_max_overlap(p, 0.01, 0.005, 0.5), 6.722835980828561e-4), 1e-13);
    // T_c = 2.943275 * 6.7228360e-4 / 0.5 = 3.9574313e-3 s
    EXPECT_LT(rel(hertz_collision_time(p, 0.01, 0.005, 0.5), 3.95743126213159e-3), 1e-13);
    // the constant is 2 Gamma(7/5) Gamma(1/2) / Gamma(9/10) = 2.943275 (often quoted 2.9432)
    EXPECT_NEAR(hertz_collision_time(p, 0.01, 0.005, 0.5) * 0.5 / hertz_max_overlap(p, 0.01, 0.005, 0.5),
                2.9432, 1e-4);
    EXPECT_EQ(collision_time(NormalModel::hertz, p, 0.01, 0.005, 0.5), hertz_collision_time(p, 0.01, 0.005, 0.5));
    // T_c falls as v^(-1/5): ten times faster is 10^0.2 = 1.5849 times shorter
    EXPECT_LT(rel(hertz_collision_time(p, 0.01, 0.005, 0.5) / hertz_collision_time(p, 0.01, 0.005, 5.0),
                  std::pow(10.0, 0.2)),
              1e-12);
}

// The constant against a direct numerical integration of the Hertz collision.
TEST(TimeStep, HertzCollisionTimeMatchesNumericalIntegration) {
    struct Case { double e, r, m, v; };
    for (const Case c : {Case{1e6, 0.01, 0.005, 0.5}, Case{3e5 / 1.82, 0.05, 10.0, 1.0}, Case{7e10, 0.002, 3e-5, 3.0}}) {
        double h_max = 0;
        const double tc = integrate_hertz_collision(c.e, c.r, c.m, c.v, h_max);
        const PairParams p = pair(c.e);
        EXPECT_LT(rel(hertz_collision_time(p, c.r, c.m, c.v), tc), 1e-6) << "E* = " << c.e;
        EXPECT_LT(rel(hertz_max_overlap(p, c.r, c.m, c.v), h_max), 1e-8) << "E* = " << c.e;
        EXPECT_NEAR(tc * c.v / h_max, 2.9432, 1e-4);
    }
}

// Rayleigh step dt_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766).
TEST(TimeStep, RayleighStep) {
    // R = 0.01 m, rho = 2500, G = 1e9, nu = 0.25: pi * 0.01 * sqrt(2.5e-6) / 0.917375 = 5.41468e-5 s
    EXPECT_LT(rel(rayleigh_step(0.01, 2500, 1e9, 0.25), 5.414682254146942e-05), 1e-13);
    // linear in R, as sqrt(rho / G)
    EXPECT_LT(rel(rayleigh_step(0.02, 2500, 1e9, 0.25), 2 * 5.414682254146942e-05), 1e-13);
    EXPECT_LT(rel(rayleigh_step(0.01, 10000, 1e9, 0.25), 2 * 5.414682254146942e-05), 1e-13);
}

// ---------------------------------------------------------------------------------------------
// Advice for a world: grains E = 1e7, nu = 0.3, rho = 2000 with radii 10, 5 and 8 mm (the
// smallest not first), and a steel floor (E = 2e11, nu = 0.3).
//  smallest grain: R = 5e-3 m, m = 2000 * 4/3 pi R^3 = 1.0471976e-3 kg
//  grain-wall:floor: E* = 1e7 * 2e11 / (0.91 (1e7 + 2e11)) = 1.09884616e7 Pa, R_ij = R, m_ij = m
//     h_max = (15 m / (16 E* sqrt R))^0.4 at v = 1 m/s, T_c = 2.943275 h_max = 8.1182434e-4 s
//  grain-grain: E* = 1e7 / 1.82 = 5.4945055e6 Pa, R_ij = R/2, m_ij = m/2: T_c = 9.3252263e-4 s
// so the wall pair is the stiffest.

namespace {

struct AdviceWorld {
    World world;
    explicit AdviceWorld(bool with_wall, NormalModel law = NormalModel::hertz) : world(config(law)) {
        MaterialDef grain;
        grain.name = "grain";
        grain.youngs_modulus = 1e7;
        grain.poisson_ratio = 0.3;
        grain.density = 2000;
        grain.gamma_n = 10;
        world.add_material(grain);
        MaterialDef steel;
        steel.name = "steel";
        steel.youngs_modulus = 2e11;
        steel.poisson_ratio = 0.3;
        world.add_material(steel);
        double x = 0;
        for (double r : {0.01, 0.005, 0.008}) {
            ParticleDef p;
            p.radius = r;
            p.position = {x, 0, 0.1};
            x += 0.1;
            world.add_particle(p);
        }
        if (with_wall) {
            WallDef floor = WallDef::plane(0, 0, 1, 0, 1);
            floor.name = "floor";
            world.add_wall(floor);
        }
    }
    static WorldConfig config(NormalModel law) {
        WorldConfig c;
        c.law.normal = law;
        return c;
    }
};

const double kSmallMass = 2000 * 4.0 / 3.0 * M_PI * 1.25e-7;  // 1.0471976e-3 kg

}  // namespace

TEST(TimeStep, AdvicePicksSmallestParticleAndStiffWall) {
    AdviceWorld w(true);
    const TimeStepAdvice a = advise_time_step(w.world, 1.0);
    EXPECT_EQ(a.stiffest_pair, "grain-wall:floor");
    EXPECT_EQ(a.impact_speed, 1.0);
    EXPECT_LT(rel(a.collision_time, 8.118243402391157e-4), 1e-12);
    EXPECT_LT(rel(a.recommended(), 8.118243402391157e-4 / 30), 1e-12);
    // critical step at the largest stiffness, k = dF/dh = 2 E* sqrt(R h_max):
    // 2 sqrt(m / k) = 4.0286595e-4 s
    EXPECT_LT(rel(a.critical_step, 4.0286594675106933e-4), 1e-12);
    // Rayleigh: pi R sqrt(rho / G) / (0.1631 nu + 0.8766) with the smallest grain,
    // G = 1e7 / 2.6: 3.8701790e-4 s (the steel has no density and no particles)
    EXPECT_LT(rel(a.rayleigh_step, 3.8701789669649513e-4), 1e-12);
}

// Spheres a pour will add count as if present: an empty world with the smallest grain to come
// gets the T_c above (a scenario that only pours printed "T_c = inf" and skipped the checks);
// one larger than the world's smallest changes nothing.
TEST(TimeStep, AdviceCountsTheSpheresAPourWillAdd) {
    WorldConfig c;
    World empty(c);
    MaterialDef grain;
    grain.name = "grain";
    grain.youngs_modulus = 1e7;
    grain.poisson_ratio = 0.3;
    grain.density = 2000;
    grain.gamma_n = 10;
    empty.add_material(grain);
    MaterialDef steel = grain;
    steel.name = "steel";
    steel.youngs_modulus = 2e11;
    steel.density = 0;
    empty.add_material(steel);
    WallDef floor = WallDef::plane(0, 0, 1, 0, 1);
    floor.name = "floor";
    empty.add_wall(floor);
    EXPECT_TRUE(std::isinf(advise_time_step(empty, 1.0).collision_time));
    const TimeStepAdvice a = advise_time_step(empty, 1.0, false, {{0, 0.008}, {0, 0.005}});
    EXPECT_EQ(a.stiffest_pair, "grain-wall:floor");
    EXPECT_LT(rel(a.collision_time, 8.118243402391157e-4), 1e-12);
    EXPECT_LT(rel(a.rayleigh_step, 3.8701789669649513e-4), 1e-12);
    AdviceWorld w(true);
    EXPECT_EQ(advise_time_step(w.world, 1.0, false, {{0, 0.009}}).collision_time,
              advise_time_step(w.world, 1.0).collision_time);
}

TEST(TimeStep, AdviceWithoutWallPicksSmallestPair) {
    AdviceWorld w(false);
    const TimeStepAdvice a = advise_time_step(w.world, 1.0);
    EXPECT_EQ(a.stiffest_pair, "grain-grain");
    EXPECT_LT(rel(a.collision_time, 9.325226340062946e-4), 1e-12);
    // k = 2 E* sqrt(R/2 h_max), m_ij = m/2: 2 sqrt(m_ij / k) = 4.6276220e-4 s
    EXPECT_LT(rel(a.critical_step, 4.6276219521219724e-4), 1e-12);
}

TEST(TimeStep, AdviceUnderHookesLaw) {
    AdviceWorld w(true, NormalModel::hooke);
    const TimeStepAdvice a = advise_time_step(w.world, 1.0);
    // Hooke's T_c does not depend on the speed; the stiffest is still the wall pair with the
    // smallest grain: k = 4/3 E* R = 4/3 * 1.09884616e7 * 5e-3 = 73256.41 N/m, gamma_n of the
    // pair = sqrt(10 * 0) = 0: T_c = pi sqrt(m / k), critical 2 sqrt(m / k)
    EXPECT_EQ(a.stiffest_pair, "grain-wall:floor");
    const double k = 4.0 / 3.0 * 10988461.565932693 * 5e-3;
    EXPECT_LT(rel(a.collision_time, M_PI * std::sqrt(kSmallMass / k)), 1e-12);
    EXPECT_LT(rel(a.critical_step, 2 * std::sqrt(kSmallMass / k)), 1e-12);
    EXPECT_EQ(advise_time_step(w.world, 10.0).collision_time, a.collision_time);
}

TEST(TimeStep, WarningAboveTcOver30Only) {
    AdviceWorld w(true);
    const double rec = 8.118243402391157e-4 / 30;  // T_c / 30 = 2.7060811e-5 s
    const auto warning = time_step_warning(w.world, 1.01 * rec, 1.0);
    ASSERT_TRUE(warning.has_value());
    EXPECT_TRUE(contains(*warning, fmt::format("{:.4g}", 1.01 * rec))) << *warning;  // the dt
    EXPECT_TRUE(contains(*warning, "2.706e-05")) << *warning;                       // T_c / 30
    EXPECT_TRUE(contains(*warning, "0.0008118")) << *warning;                       // T_c
    EXPECT_TRUE(contains(*warning, "grain-wall:floor")) << *warning;
    EXPECT_TRUE(contains(*warning, "0.0004029")) << *warning;  // the critical step
    EXPECT_FALSE(time_step_warning(w.world, 0.99 * rec, 1.0).has_value());
    EXPECT_FALSE(time_step_warning(w.world, 1e-9, 1.0).has_value());
    // the impact speed matters under Hertz: at 0.1 m/s T_c is 10^0.2 longer, so 1.01 T_c/30 at
    // 1 m/s is below T_c/30 at 0.1 m/s
    EXPECT_FALSE(time_step_warning(w.world, 1.01 * rec, 0.1).has_value());
}
