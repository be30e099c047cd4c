// The composed contact law (eqs 18-27) on hand-built contacts, and stick/slip of a sphere on a
// floor through the World.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "demmat/model/contact_law.hpp"
#include "demmat/model/law_choice.hpp"
#include "demmat/sim/body_force.hpp"
#include "demmat/sim/world.hpp"

#include "hand_contact.hpp"

using namespace demmat;

namespace {

using HertzMindlin = ContactLaw<HertzNormal, ViscousNormalDamping, KohringMindlinTangential>;
using HookeMindlin = ContactLaw<HookeNormal, ViscousNormalDamping, KohringMindlinTangential>;
using HertzFrictionless = ContactLaw<HertzNormal, ViscousNormalDamping, NoTangential>;

// The hand-built contact (support/hand_contact.hpp): n = (0.6, 0, 0.8), tangents t1 = (0.8, 0, -0.6)
// and t2 = (0, 1, 0); E* = 1e6 Pa, G* = 4e5 Pa, gamma_n = 10 1/s, gamma_t = 5 1/s, mu = 0.5;
// R_ij = 0.01 m, h = 1e-4 m, m_ij = 0.02 kg.
using test_support::expect_vec_near;
using test_support::hand_contact;
using test_support::hand_params;
using test_support::kN;
using test_support::kT1;
using test_support::kT2;

}  // namespace

TEST(ContactLaw, HertzNormalForce) {
    PairParams p = hand_params();
    p.gamma_n = 0;
    Vec3 delta;
    const auto f = HertzFrictionless::evaluate(p, hand_contact({}), delta, 1e-4);
    // 4/3 E* sqrt(R) h^1.5 = 4/3 * 1e6 * 0.1 * 1e-6 = 0.1333333 N along n
    EXPECT_NEAR(f.normal, 0.4 / 3.0, 1e-15);
    expect_vec_near(f.force, (0.4 / 3.0) * kN, 1e-15);
    EXPECT_FALSE(f.sliding);
}

TEST(ContactLaw, HookeNormalForce) {
    PairParams p = hand_params();
    p.gamma_n = 0;
    Vec3 delta;
    const auto f = HookeMindlin::evaluate(p, hand_contact({}), delta, 1e-4);
    // 4/3 E* R h = 4/3 * 1e6 * 0.01 * 1e-4 = 1.333333 N along n; no slip, no tangential force
    EXPECT_NEAR(f.normal, 4.0 / 3.0, 1e-14);
    expect_vec_near(f.force, (4.0 / 3.0) * kN, 1e-14);
}

TEST(ContactLaw, NormalViscousDamping) {
    Vec3 delta;
    // approaching at v_n = -0.5 m/s: damping -gamma_n m_ij v_n = -10 * 0.02 * (-0.5) = +0.1 N
    const auto approach = HertzFrictionless::evaluate(hand_params(), hand_contact(-0.5 * kN), delta, 1e-4);
    EXPECT_NEAR(approach.normal, 0.4 / 3.0 + 0.1, 1e-15);
    // separating at +0.5 m/s: -0.1 N; the total is not clamped (documented choice)
    const auto separate = HertzFrictionless::evaluate(hand_params(), hand_contact(0.5 * kN), delta, 1e-4);
    EXPECT_NEAR(separate.normal, 0.4 / 3.0 - 0.1, 1e-15);
    // separating fast: the damping outweighs the spring and the force turns attractive
    const auto fast = HertzFrictionless::evaluate(hand_params(), hand_contact(5.0 * kN), delta, 1e-4);
    EXPECT_NEAR(fast.normal, 0.4 / 3.0 - 1.0, 1e-14);
    // a tangential velocity does not enter the normal damping
    const auto oblique = HertzFrictionless::evaluate(hand_params(), hand_contact(-0.5 * kN + 3.0 * kT2), delta, 1e-4);
    EXPECT_NEAR(oblique.normal, 0.4 / 3.0 + 0.1, 1e-15);
    expect_vec_near(oblique.force, (0.4 / 3.0 + 0.1) * kN, 1e-15);
}

// Below the Coulomb limit the tangential force is the static one (eqs 25-27).
TEST(ContactLaw, StaticFrictionBelowCoulombLimit) {
    // v = -0.5 n + 0.01 t1: v_n = -0.5, v_t = 0.01 t1 (eq 15).
    // F_n = 0.1333333 + 0.1 = 0.2333333 N, so mu |F_n| = 0.1166667 N.
    // delta_t: 1e-5 t1 stored, + v_t dt = 1e-6 t1 -> 1.1e-5 t1 (eq 16).
    // k_t = 16/3 G* sqrt(R h) = 16/3 * 4e5 * 1e-3 = 2133.333 N/m.
    // F_s = -k_t delta_t - gamma_t m v_t = -(0.0234667 + 0.001) t1 = -0.0244667 t1  (< 0.1166667)
    Vec3 delta = 1e-5 * kT1;
    const auto f = HertzMindlin::evaluate(hand_params(), hand_contact(-0.5 * kN + 0.01 * kT1), delta, 1e-4);
    EXPECT_FALSE(f.sliding);
    EXPECT_NEAR(f.normal, 0.7 / 3.0, 1e-15);
    const Vec3 ft = f.force - f.normal * kN;
    expect_vec_near(ft, -0.0244666666666667 * kT1, 1e-15);
    expect_vec_near(delta, 1.1e-5 * kT1, 1e-20);
}

// Above it the force is Coulomb's, opposite the slip velocity, and the stored spring is
// limited to that force (so it cannot keep growing).
TEST(ContactLaw, CoulombFrictionAboveLimit) {
    // stored spring 1e-4 along t2, slip along t1: k_t |delta_t| = 0.2133 N > mu |F_n| = 0.1166667 N
    Vec3 delta = 1e-4 * kT2;
    const PairParams p = hand_params();
    const ContactKinematics c = hand_contact(-0.5 * kN + 0.01 * kT1);
    const auto f = HertzMindlin::evaluate(p, c, delta, 1e-4);
    EXPECT_TRUE(f.sliding);
    const double limit = 0.5 * (0.7 / 3.0);  // mu |F_n| = 0.1166667 N
    const Vec3 ft = f.force - f.normal * kN;
    EXPECT_NEAR(norm(ft), limit, 1e-15);
    // opposite the slip velocity t1 (eq 17, 24), whatever the stored spring's direction
    expect_vec_near(ft, -limit * kT1, 1e-15);
    // k_t |delta_t| == mu |F_n|: |delta_t| = 0.1166667 / 2133.333 = 5.46875e-5 m
    const double kt = (16.0 / 3.0) * 4e5 * 1e-3;
    EXPECT_NEAR(kt * norm(delta), limit, 1e-15);
    EXPECT_NEAR(norm(delta), 5.46875e-5, 1e-18);
    EXPECT_NEAR(dot(delta, kN), 0.0, 1e-20);
    // the limited spring is the one that would give the Coulomb force: -k_t delta_t = F_t
    expect_vec_near(-kt * delta, ft, 1e-15);
}

// Sliding without a slip velocity (the normal force dropped under a loaded spring): the
// force acts against the stored spring (eq 17, second case).
TEST(ContactLaw, CoulombFrictionWithoutSlipVelocityOpposesSpring) {
    Vec3 delta = 1e-4 * kT2;
    const auto f = HertzMindlin::evaluate(hand_params(), hand_contact(-0.5 * kN), delta, 1e-4);
    EXPECT_TRUE(f.sliding);
    const double limit = 0.5 * (0.7 / 3.0);
    expect_vec_near(f.force - f.normal * kN, -limit * kT2, 1e-15);
    EXPECT_NEAR(norm(delta) * (16.0 / 3.0) * 4e5 * 1e-3, limit, 1e-15);
}

// Exactly one side of the limit each: a spring just below sticks, just above slides.
TEST(ContactLaw, MinRuleSwitchesAtTheLimit) {
    const double kt = (16.0 / 3.0) * 4e5 * 1e-3, limit = 0.5 * (0.4 / 3.0);  // no velocity, no damping
    for (double factor : {0.999, 1.001}) {
        Vec3 delta = (factor * limit / kt) * kT1;
        const auto f = HertzMindlin::evaluate(hand_params(), hand_contact({}), delta, 1e-4);
        const double ft = norm(f.force - f.normal * kN);
        if (factor < 1) {
            EXPECT_FALSE(f.sliding);
            EXPECT_NEAR(ft, factor * limit, 1e-15);
        } else {
            EXPECT_TRUE(f.sliding);
            EXPECT_NEAR(ft, limit, 1e-15);
        }
    }
}

// As the contact turns, delta_t is projected onto the new tangent plane and keeps its length.
TEST(ContactLaw, HistoryRotatedIntoTangentPlane) {
    PairParams p = hand_params();
    p.friction = 1e6;  // no sliding: only the rotation of the spring is looked at
    const double theta = 0.1;
    ContactKinematics c = hand_contact({});
    c.normal = {std::sin(theta), 0.0, std::cos(theta)};  // the old normal was z

    // spring along x, in the old tangent plane: it turns with the normal into
    // (cos theta, 0, -sin theta), the tangent of the new plane in the x-z plane
    Vec3 delta{1e-5, 0.0, 0.0};
    HertzMindlin::evaluate(p, c, delta, 1e-4);
    expect_vec_near(delta, {1e-5 * std::cos(theta), 0.0, -1e-5 * std::sin(theta)}, 1e-20);

    // a spring with a component out of the turning plane: projection
    // d - (d.n) n = (0.6e-5 cos^2, 0.8e-5, -0.6e-5 sin cos), rescaled to |d| = 1e-5
    delta = {0.6e-5, 0.8e-5, 0.0};
    const auto f = HertzMindlin::evaluate(p, c, delta, 1e-4);
    const double ct = std::cos(theta), st = std::sin(theta);
    const Vec3 proj{0.6e-5 * ct * ct, 0.8e-5, -0.6e-5 * st * ct};
    expect_vec_near(delta, proj * (1e-5 / norm(proj)), 1e-20);
    EXPECT_NEAR(norm(delta), 1e-5, 1e-20);
    EXPECT_NEAR(dot(delta, c.normal), 0.0, 1e-20);
    // and the force is the static spring on that rotated displacement: k_t = 2133.333 N/m
    const Vec3 ft = f.force - f.normal * c.normal;
    expect_vec_near(ft, -((16.0 / 3.0) * 4e5 * 1e-3) * delta, 1e-16);
}

TEST(ContactLaw, NoTangentialGivesNormalForceOnly) {
    Vec3 delta{1e-3, 0, 0};
    const auto f = HertzFrictionless::evaluate(hand_params(), hand_contact(0.3 * kT1), delta, 1e-4);
    expect_vec_near(f.force, (0.4 / 3.0) * kN, 1e-15);
    EXPECT_EQ(delta, (Vec3{1e-3, 0, 0}));  // no history kept
    EXPECT_FALSE(HertzFrictionless::has_history);
    EXPECT_TRUE(HertzMindlin::has_history);
}

// ---------------------------------------------------------------------------------------------
// Stick and slip through the World: a sphere resting on a floor under gravity, pushed sideways.
// R = 0.01 m, rho = 2000 kg/m^3 -> m = 8.37758e-3 kg, m g = 0.0821841 N; E = 1e7 Pa, nu = 0.3
// for both sphere and floor -> E* = E / (2 (1 - nu^2)) = 5.4945e6 Pa, G* = G / (2 (2 - nu)) =
// 1.13122e6 Pa; resting overlap h = (m g / (4/3 E* sqrt R))^(2/3) = 2.32602e-5 m;
// k_t = 16/3 G* sqrt(R h) = 2909.73 N/m; mu = 0.5.

namespace {

constexpr double kR = 0.01, kRho = 2000.0, kMu = 0.5, kG = 9.81;
const double kMass = kRho * 4.0 / 3.0 * M_PI * kR * kR * kR;
const double kWeight = kMass * kG;
const double kRestOverlap = 2.3260203455172344e-05;
const double kKt = 2909.7335224445583;

// A constant sideways force along x on every particle; with at_contact it is applied at the
// contact point C with the floor z = 0 (eq 5: d_c = -(R - h/2) z, h = R - z_centre), which adds
// the torque d_c x F. Pushed there, the sphere has no tendency to roll: the contact carries
// the whole load as a shear.
class SidewaysPush final : public BodyForce {
public:
    SidewaysPush(double f, bool at_contact) : f_(f), at_contact_(at_contact) {}
    void apply(ParticleStore& p, double, std::size_t begin, std::size_t end) const override {
        for (std::size_t i = begin; i < end; ++i) {
            const Vec3 f{f_, 0.0, 0.0};
            p.force[i] += f;
            if (at_contact_) {
                const double h = p.radius[i] - p.position[i].z;
                p.torque[i] += cross(Vec3{0.0, 0.0, -(p.radius[i] - 0.5 * h)}, f);
            }
        }
    }

private:
    double f_;
    bool at_contact_;
};

struct Floor {
    World world;
    explicit Floor(IntegratorKind scheme, double push, bool at_contact) : world(config(scheme)) {
        MaterialDef m;
        m.name = "grain";
        m.youngs_modulus = 1e7;
        m.poisson_ratio = 0.3;
        m.gamma_n = 200.0;
        m.gamma_t = 200.0;
        m.friction = kMu;
        m.density = kRho;
        world.add_material(m);
        WallDef floor = WallDef::plane_through({0, 0, 0}, {0, 0, 1});
        floor.name = "floor";
        world.add_wall(floor);
        ParticleDef p;
        p.radius = kR;
        p.position = {0.0, 0.0, kR - kRestOverlap};  // at rest on the floor
        world.add_particle(p);
        world.add_body_force(std::make_unique<SidewaysPush>(push, at_contact));
    }
    static WorldConfig config(IntegratorKind scheme) {
        WorldConfig c;
        c.dt = 1e-5;  // the resting contact's normal period is 2 pi / 795 rad/s = 7.9 ms
        c.gravity = {0, 0, -kG};
        c.integrator = scheme;
        return c;
    }
    double x() const { return world.particles().position[0].x; }
    double vx() const { return world.particles().velocity[0].x; }
    double wy() const { return world.particles().angular_velocity[0].y; }
};

class StickSlip : public ::testing::TestWithParam<IntegratorKind> {};

}  // namespace

// The weight of the sphere is carried by the floor (sanity of the set-up).
TEST_P(StickSlip, RestingSphereStaysAtRest) {
    Floor f(GetParam(), 0.0, false);
    f.world.run(2000);
    EXPECT_LT(std::abs(f.x()), 1e-12);
    EXPECT_NEAR(f.world.particles().position[0].z, kR - kRestOverlap, 1e-3 * kRestOverlap);
}

// Pushed at the contact point with F = mu m g / 2: the contact sticks. The spring settles at
// delta_t = F / k_t; momentum balance about the contact (m v + I w / R = 0, starting from rest)
// splits it between translation and rotation: delta_t = x - R theta_y = x (1 + m R^2 / I) = 3.5 x,
// so x = F / (3.5 k_t) = 2.0175e-6 m, 2e-4 R.
TEST_P(StickSlip, SticksBelowCoulombLimit) {
    const double push = 0.5 * kMu * kWeight;
    Floor f(GetParam(), push, true);
    double max_x = 0;
    for (int s = 0; s < 20000; ++s) {  // 0.2 s, ~25 tangential periods
        f.world.step();
        max_x = std::max(max_x, std::abs(f.x()));
        ASSERT_EQ(f.world.contact_stats().sliding, 0u) << "step " << s;
    }
    // a step load on a spring overshoots at most twice its static displacement
    EXPECT_LT(max_x, 2.0 * push / (3.5 * kKt));
    EXPECT_NEAR(f.x(), push / (3.5 * kKt), 0.01 * push / (3.5 * kKt));  // measured 0.17% off (h/R terms)
    EXPECT_LT(std::abs(f.vx()), 1e-6);
    EXPECT_EQ(f.world.contact_stats().wall_contacts, 1u);
}

// Pushed at the contact point with F = 2 mu m g: it slides; friction is at its limit mu m g, so
// a = (F - mu m g) / m = mu g = 4.905 m/s^2.
TEST_P(StickSlip, SlidesAboveCoulombLimit) {
    const double push = 2.0 * kMu * kWeight;
    Floor f(GetParam(), push, true);
    f.world.run(2000);  // 0.02 s: the spring has loaded up and the contact slides
    const double t0 = f.world.time(), v0 = f.vx();
    f.world.run(5000);
    EXPECT_EQ(f.world.contact_stats().sliding, 1u);
    const double a = (f.vx() - v0) / (f.world.time() - t0);
    EXPECT_NEAR(a, kMu * kG, 0.01 * kMu * kG);
}

// Pushed at the centre with F = 2 mu m g, it rolls without slipping: m a = F - f, I a / R^2 = f
// (friction's torque f R spins it up) -> a = F / (m + I / R^2) = 5 F / (7 m) = 10/7 mu g, with
// f = 2 F / 7 = 4/7 mu m g below the Coulomb limit, so the contact sticks while the sphere
// moves without bound. (Rolling needs f <= mu m g, i.e. F <= 3.5 mu m g.)
TEST_P(StickSlip, RollsWhenPushedAtCentreBelowRollingLimit) {
    const double push = 2.0 * kMu * kWeight;
    Floor f(GetParam(), push, false);
    f.world.run(2000);
    const double t0 = f.world.time(), v0 = f.vx();
    for (int s = 0; s < 5000; ++s) {
        f.world.step();
        ASSERT_EQ(f.world.contact_stats().sliding, 0u) << "step " << s;
    }
    const double a = (f.vx() - v0) / (f.world.time() - t0);
    EXPECT_NEAR(a, 10.0 / 7.0 * kMu * kG, 0.01 * 10.0 / 7.0 * kMu * kG);
    // rolling: the contact point is at rest, v = w_y R (the lever arm is R - h/2)
    EXPECT_NEAR(f.vx(), f.wy() * (kR - 0.5 * kRestOverlap), 1e-3 * f.vx());
}

// Pushed at the centre with F = 5 mu m g > 3.5 mu m g, friction cannot keep it rolling: it
// slides with friction at the limit, a = (F - mu m g) / m = 4 mu g = 19.62 m/s^2 while the
// friction torque mu m g R spins it up at 5 mu g / (2 R); the contact point keeps slipping
// forward at (4 - 2.5) mu g t.
TEST_P(StickSlip, SlidesWhenPushedAtCentreAboveRollingLimit) {
    const double push = 5.0 * kMu * kWeight;
    Floor f(GetParam(), push, false);
    f.world.run(2000);
    const double t0 = f.world.time(), v0 = f.vx(), w0 = f.wy();
    f.world.run(5000);
    EXPECT_EQ(f.world.contact_stats().sliding, 1u);
    const double dt = f.world.time() - t0;
    EXPECT_NEAR((f.vx() - v0) / dt, 4.0 * kMu * kG, 0.01 * 4.0 * kMu * kG);
    // the torque's arm is R - h/2 rather than R: 1e-3 relative, inside the tolerance
    const double alpha = 2.5 * kMu * kG / kR;
    EXPECT_NEAR((f.wy() - w0) / dt, alpha, 0.01 * alpha);
}

INSTANTIATE_TEST_SUITE_P(Integrators, StickSlip,
                         ::testing::Values(IntegratorKind::gear5, IntegratorKind::velocity_verlet),
                         [](const auto& info) { return to_string(info.param); });
