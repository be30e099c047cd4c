// Friction benchmarks with closed-form answers (rigid-body mechanics), which check the
// tangential force, its Coulomb limit and the torques together:
//  - a sphere on an incline rolls without slipping at a = 5/7 g sin(theta) when
//    tan(theta) < 7/2 mu, and slides at a = g (sin(theta) - mu cos(theta)) above;
//  - an oblique impact in the gross-sliding regime (Chung & Ooi 2011, test 6 and Thornton's
//    analysis): the tangential impulse is mu times the normal one, so the spin after impact is
//    w = 5 mu (1 + e) v_n / (2 R) and the tangential velocity drops by mu (1 + e) v_n.
#include <gtest/gtest.h>

#include <cmath>

#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

struct Incline {
    double theta_deg, mu;
    IntegratorKind scheme;
    // >= 0: the sphere's material has mu = 0.5 and the incline's 0.8 (mixed: 0.63), and this is
    // their pair's own mu ([materials.A.pairs.B]), which the contact must take
    double pair_mu = -1.0;
};

// Acceleration along the slope, measured between 0.05 s and 0.25 s.
double incline_acceleration(const Incline& c, double& slip_speed) {
    const double th = c.theta_deg * M_PI / 180.0, g = 9.81, R = 0.01;
    WorldConfig cfg;
    cfg.dt = 2e-6;
    cfg.gravity = {g * std::sin(th), 0.0, -g * std::cos(th)};
    cfg.integrator = c.scheme;
    World w(cfg);
    MaterialDef m;
    m.name = "steel";
    m.youngs_modulus = 1e7;
    m.poisson_ratio = 0.3;
    m.gamma_n = 200.0;
    m.gamma_t = 200.0;
    m.friction = c.mu;
    m.density = 2500.0;
    int mat = w.add_material(m), floor = mat;
    if (c.pair_mu >= 0) {
        MaterialDef wall = m;
        wall.name = "wall";
        wall.friction = 0.8;
        floor = w.add_material(wall);
        m.name = "grain";
        m.friction = 0.5;
        m.pair_restitution.push_back({"wall"});
        m.pair_restitution.back().friction = c.pair_mu;
        mat = w.add_material(m);
    }
    w.add_wall(WallDef::plane(0, 0, 1, 0, floor));
    // start at the static overlap, so no bounce
    ParticleDef p;
    p.radius = R;
    p.material = mat;
    const double mass = 2500.0 * 4.0 / 3.0 * M_PI * R * R * R;
    const double e_star = 1e7 / (2 * (1 - 0.09));
    const double h = std::pow(mass * g * std::cos(th) / (4.0 / 3.0 * e_star * std::sqrt(R)), 2.0 / 3.0);
    p.position = {0, 0, R - h};
    w.add_particle(p);
    w.run(static_cast<std::uint64_t>(0.05 / cfg.dt));
    const double v0 = w.particles().velocity[0].x;
    w.run(static_cast<std::uint64_t>(0.2 / cfg.dt));
    const auto& s = w.particles();
    // slip speed of the contact point: v + w x (-R n)
    slip_speed = std::abs(s.velocity[0].x + cross(s.angular_velocity[0], Vec3{0, 0, -R}).x);
    return (s.velocity[0].x - v0) / 0.2;
}

}  // namespace

// The tangential spring's compliance and the damped start leave the measured acceleration
// close to the rigid-body value (measured: 0.9993 of it rolling, 1.0000 sliding); asserted
// within 0.5 %.
TEST(FrictionBenchmarks, SphereRollsWithoutSlippingOnAGentleIncline) {
    for (auto scheme : {IntegratorKind::gear5, IntegratorKind::velocity_verlet}) {
        double slip = 0;
        const double a = incline_acceleration({20.0, 0.5, scheme}, slip);
        EXPECT_NEAR(a / (5.0 / 7.0 * 9.81 * std::sin(20.0 * M_PI / 180.0)), 1.0, 5e-3) << to_string(scheme);
        EXPECT_LT(slip, 1e-3) << "the contact point should stick";
    }
}

TEST(FrictionBenchmarks, SphereSlidesOnASteepIncline) {
    for (auto scheme : {IntegratorKind::gear5, IntegratorKind::velocity_verlet}) {
        double slip = 0;
        const double th = 60.0 * M_PI / 180.0, mu = 0.1;  // tan 60 = 1.73 > 7/2 mu = 0.35
        const double a = incline_acceleration({60.0, mu, scheme}, slip);
        EXPECT_NEAR(a / (9.81 * (std::sin(th) - mu * std::cos(th))), 1.0, 5e-3) << to_string(scheme);
        EXPECT_GT(slip, 0.1) << "the contact point should slip";
    }
}

// A grain-wall mu of its own (the pair override, where the mixed mu would be 0.63 and the
// sphere would roll): the sphere slides at g (sin - mu cos) with the pair's mu = 0.1, as above.
TEST(FrictionBenchmarks, PairFrictionOverridesTheMixedValue) {
    double slip = 0;
    const double th = 60.0 * M_PI / 180.0, mu = 0.1;
    const double a = incline_acceleration({60.0, 0.0, IntegratorKind::velocity_verlet, mu}, slip);
    EXPECT_NEAR(a / (9.81 * (std::sin(th) - mu * std::cos(th))), 1.0, 5e-3);
    EXPECT_GT(slip, 0.1) << "the contact point should slip";
}

TEST(FrictionBenchmarks, ObliqueImpactInGrossSlidingMatchesImpulseTheory) {
    const double R = 0.005, vn = 0.5, vt = 1.5, mu = 0.1;  // tan(alpha) = 3 > 7 mu
    for (auto scheme : {IntegratorKind::gear5, IntegratorKind::velocity_verlet}) {
        WorldConfig cfg;
        cfg.integrator = scheme;
        cfg.law = {NormalModel::hertz, TangentialModel::kohring_mindlin};
        World w(cfg);
        MaterialDef m;
        m.name = "glass";
        m.youngs_modulus = 5e9;
        m.poisson_ratio = 0.25;
        m.friction = mu;
        m.density = 2500.0;
        const int mat = w.add_material(m);
        w.add_wall(WallDef::plane(0, 0, 1, 0, mat));
        ParticleDef p;
        p.radius = R;
        p.material = mat;
        p.position = {0, 0, R};
        p.velocity = {vt, 0, -vn};
        w.add_particle(p);
        const auto& s = w.particles();
        const double tc = hertz_collision_time(w.materials().pair(mat, mat), R, s.mass[0], vn);
        w.set_dt(tc / 200);
        w.run(400);  // two contact durations: the contact is over
        ASSERT_EQ(w.contact_stats().contacts(), 0u);
        const double e = s.velocity[0].z / vn;  // elastic: close to 1
        EXPECT_NEAR(e, 1.0, 1e-3);
        const double impulse_t = mu * (1 + e) * vn;  // per unit mass
        EXPECT_NEAR(s.velocity[0].x, vt - impulse_t, 2e-3 * impulse_t) << to_string(scheme);
        // spin about y: the friction force -x at the contact point below the centre gives -w_y... sign:
        // T = (-R z) x (-F x) = R F (z x x) = R F y, so w_y = +5 impulse_t / (2 R)
        EXPECT_NEAR(s.angular_velocity[0].y, 5.0 * impulse_t / (2.0 * R), 2e-3 * 5.0 * impulse_t / (2.0 * R))
            << to_string(scheme);
    }
}

// The same gross-sliding impact on soft spheres, for each lever-arm rule and each sliding rule.
// The friction force is mu F_n throughout, so the tangential impulse is mu (1 + e) m v_n
// whatever the lever; the spin is the integral of lever x friction over I = 2/5 m R^2:
//  - lever R (contact.lever_arm = "radius"): w_R = 5 mu (1 + e) v_n / (2 R), impulse theory;
//  - lever R - h/2 (eq 5, "reduced"): w = mu (R J_n - 1/2 int h F_n dt) / I, and for an elastic
//    Hertz impact (m h'' = -k h^(3/2), k = 4/3 E* R^(1/2), peak overlap
//    h_max = (5 m v_n^2 / (4 k))^(2/5)), int h F_n dt = k int h^(5/2) dt over approach and
//    rebound = 2 k h_max^(7/2) / v_n * int_0^1 u^(5/2) / sqrt(1 - u^(5/2)) du, the integral being
//    2/5 B(7/5, 1/2) (s = u^(5/2)); with J_n = 2 m v_n and k h_max^(5/2) = 5/4 m v_n^2 that gives
//    w = w_R (1 - B(7/5, 1/2) h_max / (4 R)), B(7/5, 1/2) = Gamma(7/5) Gamma(1/2) / Gamma(19/10).
// E = 1e7 Pa, R = 5 mm, v_n = 0.5 m/s: h_max / R = 4.6 %, so the two rules are 1.9 % apart. Each
// is asserted within 1e-5 of its own prediction: the integration error at dt = T_c / 200 is of
// order (dt / T_c)^2 and smaller for Gear (measured 2e-7 Verlet, 2e-8 Gear), so the other rule's
// prediction fails by a thousand times the tolerance (tried by swapping the rule). Both sliding rules give the same result here: the slip
// never reverses, so the spring's direction is the slip's.
TEST(FrictionBenchmarks, GrossSlidingSpinFollowsTheLeverArmRule) {
    const double R = 0.005, vn = 0.5, vt = 1.5, mu = 0.1, E = 1e7, nu = 0.25, rho = 2500.0;
    const double beta = std::tgamma(1.4) * std::tgamma(0.5) / std::tgamma(1.9);
    for (auto lever : {LeverArmRule::reduced, LeverArmRule::radius})
        for (auto sliding : {SlidingRule::slip_velocity, SlidingRule::spring_direction})
            for (auto scheme : {IntegratorKind::gear5, IntegratorKind::velocity_verlet}) {
                WorldConfig cfg;
                cfg.integrator = scheme;
                cfg.law.lever_arm = lever;
                cfg.law.sliding = sliding;
                World w(cfg);
                MaterialDef m;
                m.name = "soft";
                m.youngs_modulus = E;
                m.poisson_ratio = nu;
                m.friction = mu;
                m.density = rho;
                const int mat = w.add_material(m);
                w.add_wall(WallDef::plane(0, 0, 1, 0, mat));
                ParticleDef p;
                p.radius = R;
                p.material = mat;
                p.position = {0, 0, R};
                p.velocity = {vt, 0, -vn};
                w.add_particle(p);
                const auto& s = w.particles();
                const PairParams& pair = w.materials().pair(mat, mat);
                const double tc = hertz_collision_time(pair, R, s.mass[0], vn);
                w.set_dt(tc / 200);
                w.run(400);
                ASSERT_EQ(w.contact_stats().contacts(), 0u);
                const double e = s.velocity[0].z / vn;
                const double w_radius = 5.0 * mu * (1 + e) * vn / (2.0 * R);
                const double k = 4.0 / 3.0 * pair.e_eff * std::sqrt(R);
                const double h_max = std::pow(5.0 * s.mass[0] * vn * vn / (4.0 * k), 0.4);
                const double w_reduced = w_radius * (1.0 - beta * h_max / (4.0 * R));
                const double expected = lever == LeverArmRule::radius ? w_radius : w_reduced;
                const std::string what = to_string(lever) + ", " + to_string(sliding) + ", " + to_string(scheme);
                EXPECT_NEAR(s.angular_velocity[0].y / expected, 1.0, 1e-5) << what;
                EXPECT_NEAR(s.velocity[0].x, vt - mu * (1 + e) * vn, 2e-3 * mu * (1 + e) * vn) << what;
                EXPECT_GT(w_radius / w_reduced - 1.0, 0.01);
                std::printf("%s: spin %.6f rad/s, predicted %.6f (R) / %.6f (R - h/2), h_max / R = %.4f\n",
                            what.c_str(), s.angular_velocity[0].y, w_radius, w_reduced, h_max / R);
            }
}
