// The contact law's choices beyond the paper (docs/models.md), each against what it should be:
//  - sliding rule: an oblique impact at a small angle, where the slip reverses while the
//    tangential spring is loaded, run through the World with each rule and compared with an
//    independent re-implementation of the same impact (a sphere on a plane, written out in
//    x, z and the spin, with the paper's rule or LAMMPS's `mindlin` update,
//    src/GRANULAR/gran_sub_mod_tangential.cpp): the two rules give different exit spins, each
//    matching its own reference.
//  - normal force: the damped linear impact with the signed and the clipped force, against the
//    closed forms of validation/linear_contact_solution.hpp (restitution and force duration).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <toml++/toml.h>

#include "demmat/io/scenario.hpp"
#include "demmat/model/restitution.hpp"
#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"
#include "demmat/validation/linear_contact_solution.hpp"

#include "hand_contact.hpp"

using namespace demmat;

namespace {

// A sphere hitting a plane floor z = 0 of its own material, obliquely, with no initial spin.
struct Impact {
    double radius = 0.01, youngs = 1e7, poisson = 0.3, density = 2500.0;
    double friction = 0.3, gamma_n = 0.0, gamma_t = 0.0;  // 1/s
    double vn = 0.5, vt = 0.1;                            // m/s, approach and sideways speed
    double mass() const { return density * 4.0 / 3.0 * M_PI * radius * radius * radius; }
};

struct Exit {
    double vx, vz, spin;  // velocity and angular velocity about y after the contact
};

MaterialDef material(const Impact& c) {
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = c.youngs;
    m.poisson_ratio = c.poisson;
    m.gamma_n = c.gamma_n;
    m.gamma_t = c.gamma_t;
    m.friction = c.friction;
    m.density = c.density;
    return m;
}

// The step of both runs: 1/200 of the Hertz collision time at the impact speed.
double impact_dt(const Impact& c) {
    MaterialTable t;
    const int m = t.add(material(c));
    return hertz_collision_time(t.pair(m, m), c.radius, c.mass(), c.vn) / 200.0;
}

Exit world_impact(const Impact& c, const LawChoice& law, int steps, std::size_t* sliding_steps = nullptr) {
    WorldConfig cfg;
    cfg.integrator = IntegratorKind::velocity_verlet;
    cfg.law = law;
    cfg.dt = impact_dt(c);
    World w(cfg);
    const int mat = w.add_material(material(c));
    w.add_wall(WallDef::plane(0, 0, 1, 0, mat));
    ParticleDef p;
    p.radius = c.radius;
    p.material = mat;
    p.position = {0, 0, c.radius};  // touching
    p.velocity = {c.vt, 0, -c.vn};
    w.add_particle(p);
    std::size_t slid = 0;
    for (int k = 0; k < steps; ++k) {
        w.step();
        slid += w.contact_stats().sliding;
    }
    EXPECT_EQ(w.contact_stats().contacts(), 0u) << "the contact should be over";
    if (sliding_steps) *sliding_steps = slid;
    const auto& s = w.particles();
    return {s.velocity[0].x, s.velocity[0].z, s.angular_velocity[0].y};
}

enum class Rule { paper, lammps };

// The same impact written out independently: Hertz normal force with viscous damping, the
// tangential spring k_t = 16/3 G* sqrt(R h) with its dashpot, the lever arm R - h/2 (eq 5),
// integrated by velocity Verlet as demmat's scheme does it (positions by a Taylor step, forces
// at the predicted velocity v + dt a, then the velocity corrected by dt/2 (a_new - a_old)).
// Along x only, so every vector of the tangential law is a signed number.
Exit reference_impact(const Impact& c, Rule rule, int steps) {
    const double R = c.radius, m = c.mass(), I = 0.4 * m * R * R, dt = impact_dt(c);
    const double e_star = c.youngs / (2.0 * (1.0 - c.poisson * c.poisson));      // eq 19, same material
    const double g = c.youngs / (2.0 * (1.0 + c.poisson));
    const double g_star = g / (2.0 * (2.0 - c.poisson));                           // eq 26, same material
    double z = R, vx = c.vt, vz = -c.vn, w = 0.0, ax = 0.0, az = 0.0, alpha = 0.0, delta = 0.0;
    for (int k = 0; k < steps; ++k) {
        z += dt * vz + 0.5 * dt * dt * az;
        const double vxp = vx + dt * ax, vzp = vz + dt * az, wp = w + dt * alpha;
        const double h = R - z;
        double fx = 0.0, fz = 0.0, torque = 0.0;
        if (h > 0.0) {
            const double arm = R - 0.5 * h;
            // contact point velocity v + w x d, d = -arm z: (w y) x (-arm z) = -arm w x
            const double slip = vxp - arm * wp;
            fz = (4.0 / 3.0) * e_star * std::sqrt(R) * std::pow(h, 1.5) - c.gamma_n * m * vzp;
            const double cap = c.friction * std::abs(fz);
            const double kt = (16.0 / 3.0) * g_star * std::sqrt(R * h);
            delta += slip * dt;
            const double viscous = c.gamma_t * m * slip;
            fx = -kt * delta - viscous;
            if (std::abs(fx) > cap) {
                if (rule == Rule::paper) {
                    // eqs 17, 24: against the slip velocity (or the spring when it does not slip)
                    const double t = std::abs(slip) * dt > 1e-9 * std::abs(delta) ? (slip > 0 ? 1.0 : -1.0)
                                                                                  : (delta > 0 ? 1.0 : -1.0);
                    fx = -cap * t;
                    delta = cap / kt * t;
                } else if (delta != 0.0) {
                    // LAMMPS: the trial force scaled to the limit, the spring set to its elastic part
                    fx *= cap / std::abs(fx);
                    delta = -(fx + viscous) / kt;
                } else {
                    fx = 0.0;
                }
            }
            torque = -arm * fx;  // (-arm z) x (fx x) = -arm fx y
        } else {
            delta = 0.0;
        }
        const double ax_new = fx / m, az_new = fz / m, alpha_new = torque / I;
        vx = vxp + 0.5 * dt * (ax_new - ax);
        vz = vzp + 0.5 * dt * (az_new - az);
        w = wp + 0.5 * dt * (alpha_new - alpha);
        ax = ax_new;
        az = az_new;
        alpha = alpha_new;
    }
    return {vx, vz, w};
}

LawChoice law_with(SlidingRule rule) {
    LawChoice law;
    law.sliding = rule;
    return law;
}

// The hand-built contact of test_contact_law.cpp (support/hand_contact.hpp): n = (0.6, 0, 0.8),
// tangents t1, t2; E* = 1e6, G* = 4e5 Pa, gamma_n = 10, gamma_t = 5 1/s, mu = 0.5; R_ij = 0.01 m,
// h = 1e-4 m, m_ij = 0.02 kg.
using test_support::expect_vec_near;
using test_support::hand_contact;
using test_support::hand_params;
using test_support::kN;
using test_support::kT1;
using test_support::kT2;

}  // namespace

// One sliding evaluation by hand. Stored spring 1e-4 t2, slip 0.01 t1 over dt = 1e-4 s:
// delta = 1e-4 t2 + 1e-6 t1; k_t = 16/3 G* sqrt(R h) = 2133.333 N/m; viscous gamma_t m v_t =
// 1e-3 t1; trial F_s = -k_t delta - viscous = -0.0031333 t1 - 0.2133333 t2, beyond the limit
// mu |F_n| = 0.5 (0.1333333 + 0.1) = 0.1166667 N (approach at 0.5 m/s).
//  - paper: -0.1166667 t1 (against the slip), spring 0.1166667 / k_t t1;
//  - spring direction: 0.1166667 F_s / |F_s|, nearly along -t2 (the spring's own direction),
//    and the spring reset so that -k_t delta - viscous is that force.
TEST(LawChoices, SlidingRulesOnOneHandBuiltContact) {
    using Paper = ContactLaw<HertzNormal, ViscousNormalDamping, SpringCoulombTangential<SlipVelocitySliding>>;
    using Lammps = ContactLaw<HertzNormal, ViscousNormalDamping, SpringCoulombTangential<SpringDirectionSliding>>;
    const ContactKinematics c = hand_contact(-0.5 * kN + 0.01 * kT1);
    const double kt = (16.0 / 3.0) * 4e5 * 1e-3, limit = 0.5 * (0.4 / 3.0 + 0.1);
    const Vec3 viscous = 1e-3 * kT1;
    const Vec3 trial = -kt * (1e-4 * kT2 + 1e-6 * kT1) - viscous;

    Vec3 delta = 1e-4 * kT2;
    const auto paper = Paper::evaluate(hand_params(), c, delta, 1e-4);
    EXPECT_TRUE(paper.sliding);
    expect_vec_near(paper.force - paper.normal * kN, -limit * kT1, 1e-15);
    expect_vec_near(delta, (limit / kt) * kT1, 1e-19);

    delta = 1e-4 * kT2;
    const auto spring = Lammps::evaluate(hand_params(), c, delta, 1e-4);
    EXPECT_TRUE(spring.sliding);
    const Vec3 ft = spring.force - spring.normal * kN;
    expect_vec_near(ft, (limit / norm(trial)) * trial, 1e-15);
    EXPECT_NEAR(norm(ft), limit, 1e-15);
    expect_vec_near(-kt * delta - viscous, ft, 1e-15);  // the viscous part stored in the spring
    EXPECT_NEAR(dot(delta, kN), 0.0, 1e-20);
    // below the limit both rules are the same static spring
    for (double stored : {1e-6, -2e-6}) {
        Vec3 d1 = stored * kT2, d2 = d1;
        const auto a = Paper::evaluate(hand_params(), c, d1, 1e-4);
        const auto b = Lammps::evaluate(hand_params(), c, d2, 1e-4);
        EXPECT_FALSE(a.sliding);
        EXPECT_EQ(a.force, b.force);
        EXPECT_EQ(d1, d2);
    }
}

// Other codes' conventions (contact.tangential_damping = "normal", contact.shear_mixing =
// "arithmetic"), against their closed forms on a grain (E = 1e7, nu = 0.2) against steel
// (E = 2e11, nu = 0.3), gamma_n 10 and 40, gamma_t 2 and 3 1/s:
//  - c_t = c_n: the pair's gamma_t is its gamma_n, sqrt(10 x 40) = 20 1/s, and a sticking
//    contact's first evaluation is F_t = -k_t v_t dt - gamma_n m_ij v_t exactly;
//  - Yade's k_t = 2 sqrt(4 R) G_avg / (2 - nu_avg) sqrt(h) (HertzMindlin.cpp, Kso) equals 8 G* a
//    with the arithmetic G* (to 1e-14): 4748 x the k_t of eq 26 for this soft grain on steel
//    (eq 26 is ruled by the softer material, the mean by the stiffer).
TEST(LawChoices, OtherCodesConventionsMatchTheirClosedForms) {
    const auto table = [](bool damping_from_normal, bool arithmetic) {
        MaterialTable t;
        LawChoice law;
        law.tangential_stiffness = TangentialStiffness::mindlin;
        law.tangential_damping_from_normal = damping_from_normal;
        law.shear_modulus_arithmetic = arithmetic;
        t.set_law_parameters(law_parameters(law));
        MaterialDef grain;
        grain.name = "grain";
        grain.youngs_modulus = 1e7;
        grain.poisson_ratio = 0.2;
        grain.gamma_n = 10.0;
        grain.gamma_t = 2.0;
        grain.friction = 0.5;
        grain.density = 2500.0;
        MaterialDef steel = grain;
        steel.name = "steel";
        steel.youngs_modulus = 2e11;
        steel.poisson_ratio = 0.3;
        steel.gamma_n = 40.0;
        steel.gamma_t = 3.0;
        t.add(grain);
        t.add(steel);
        return t;
    };
    const MaterialTable paper = table(false, false), dashpot = table(true, false), yade = table(false, true);
    EXPECT_EQ(paper.pair(0, 1).gamma_t, std::sqrt(2.0 * 3.0));
    EXPECT_EQ(dashpot.pair(0, 1).gamma_t, 20.0);
    EXPECT_EQ(dashpot.pair(0, 0).gamma_t, 10.0);
    EXPECT_EQ(dashpot.pair(0, 1).g_eff, paper.pair(0, 1).g_eff) << "the stiffness is not changed";
    using Law = ContactLaw<HertzNormal, ViscousNormalDamping, SpringCoulombTangential<SlipVelocitySliding>>;
    const Vec3 vt = 1e-4 * kT1;
    const ContactKinematics c = hand_contact(-0.5 * kN + vt);
    Vec3 delta;
    const double dt = 1e-5;
    const auto f = Law::evaluate(dashpot.pair(0, 1), c, delta, dt);
    ASSERT_FALSE(f.sliding);
    const double kt = 8.0 * dashpot.pair(0, 1).g_eff * c.contact_radius;
    // to the rounding of f.force - f.normal n (|F_n| = 0.4 N)
    expect_vec_near(f.force - f.normal * kN, -kt * dt * vt - 20.0 * c.m_eff * vt, 1e-15);
    // Yade's Kso with G and nu averaged
    const double g_avg = 0.5 * (1e7 / 2.4 + 2e11 / 2.6), nu_avg = 0.25, r = c.r_eff, h = c.overlap;
    const double kso = 2.0 * std::sqrt(4.0 * r) * g_avg / (2.0 - nu_avg);
    const double ours = 8.0 * yade.pair(0, 1).g_eff * std::sqrt(r * h);
    EXPECT_NEAR(ours / (kso * std::sqrt(h)), 1.0, 1e-14);
    const double ratio = yade.pair(0, 1).g_eff / paper.pair(0, 1).g_eff;
    EXPECT_NEAR(ratio, 4747.8, 0.1);
    EXPECT_NEAR(yade.pair(0, 0).g_eff, paper.pair(0, 0).g_eff, 1e-9 * paper.pair(0, 0).g_eff)
        << "like materials: the two rules agree";
    std::printf("arithmetic G* over eq 26's for grain on steel: %.1f\n", ratio);
}

// Two impacts where the rules part, with the ratio r = tan(alpha) / mu = v_t / (mu v_n) of the
// approach (rigid-body theory: the contact ends rolling below r = 7/2 (1 + e) = 7, sliding
// above; a scan of r at this material gave identical exit spins for both rules below r = 3.5
// when undamped):
//  - elastic, r = 5: the contact slides at first, its slip then reaches zero while the spring is
//    loaded. The paper's rule ends close to rigid rolling, w = 5 v_t / (7 R) = 53.6 rad/s (the
//    spring is turned with the slip and loses its recoil); LAMMPS's keeps the recoil and leaves
//    at 71.9 rad/s. Measured difference 35 %, asserted above 10 %.
//  - damped (gamma_n = gamma_t = 20 1/s), r = 1.5: sticking for most of the contact, sliding
//    near separation, where LAMMPS's spring reset stores the dashpot's part of the force in the
//    spring. Measured difference 2.6 %, asserted above 1 %.
// Each World run is checked against the reference of its own rule. The two compute the same
// arithmetic in another order, so they agree to round-off (measured: about 1e-13); 1e-9 of the
// exit spin leaves room for that and is far below the rules' difference. Swapping the rule in
// the World (tried) fails both comparisons.
TEST(LawChoices, SlidingRulesGiveDifferentExitSpinsEachAsItsReference) {
    struct Case {
        double gamma, r, min_difference;
    };
    for (const Case& k : {Case{0.0, 5.0, 0.10}, Case{20.0, 1.5, 0.01}}) {
        Impact c;
        c.gamma_n = c.gamma_t = k.gamma;
        c.vt = k.r * c.friction * c.vn;
        const int steps = 500;  // 2.5 collision times
        std::size_t slid_paper = 0, slid_spring = 0;
        const Exit paper = world_impact(c, law_with(SlidingRule::slip_velocity), steps, &slid_paper);
        const Exit spring = world_impact(c, law_with(SlidingRule::spring_direction), steps, &slid_spring);
        const Exit ref_paper = reference_impact(c, Rule::paper, steps);
        const Exit ref_spring = reference_impact(c, Rule::lammps, steps);
        const std::string what = "gamma " + std::to_string(k.gamma) + ", r " + std::to_string(k.r);
        EXPECT_GT(slid_paper, 0u) << what;
        EXPECT_GT(slid_spring, 0u) << what;

        const double tol = 1e-9 * std::abs(ref_paper.spin);
        EXPECT_NEAR(paper.spin, ref_paper.spin, tol) << what;
        EXPECT_NEAR(spring.spin, ref_spring.spin, tol) << what;
        EXPECT_NEAR(paper.vx, ref_paper.vx, 1e-9 * c.vt) << what;
        EXPECT_NEAR(spring.vx, ref_spring.vx, 1e-9 * c.vt) << what;
        EXPECT_NEAR(paper.vz, ref_paper.vz, 1e-9 * c.vn) << what;
        EXPECT_NEAR(spring.vz, ref_spring.vz, 1e-9 * c.vn) << what;
        // and the two rules differ far beyond that
        EXPECT_GT(std::abs(paper.spin - spring.spin), k.min_difference * std::abs(paper.spin))
            << what << ": paper " << paper.spin << " rad/s, spring direction " << spring.spin << " rad/s";
        std::printf("%s: exit spin slip_velocity %.9g rad/s (reference %.9g), spring_direction %.9g rad/s "
                    "(reference %.9g), %.3g %% apart; |world - reference| %.2g and %.2g rad/s\n",
                    what.c_str(), paper.spin, ref_paper.spin, spring.spin, ref_spring.spin,
                    100.0 * (spring.spin - paper.spin) / paper.spin, std::abs(paper.spin - ref_paper.spin),
                    std::abs(spring.spin - ref_spring.spin));
    }
}

// The damped Hooke impact of Table 1 (R = 0.05 m, m = 10 kg, E = 3e5 Pa, nu = 0.3 on a wall of
// the same material, gamma_n = 10 1/s, v0 = 1 m/s): k = 4/3 E* R = 10989 N/m, w0 = sqrt(k / m)
// = 33.15 rad/s. The closed forms (linear_contact_solution.hpp, derived there):
//  - signed force: the contact lasts pi / w_d = 0.0959 s, e = exp(-gamma pi / (2 w_d)) = 0.6194;
//  - clipped: the force ends when w0^2 h + gamma h' = 0, at t* = (pi - atan2(2 beta w_d,
//    w0^2 - 2 beta^2)) / w_d = 0.0866 s (beta = gamma / 2), with e = exp(-beta t*) = 0.6486, and
//    the bodies part with no force (the overlap closes later).
// Tolerance: velocity Verlet is second order for a smooth force, but the damping force jumps
// from 0 to gamma m v0 at first contact and, with the signed force, from -gamma m e v0 to 0 at
// separation; a jump misplaced by up to one step changes the impulse by up to jump x dt, so
// |e - e_exact| <= gamma dt (1 + e): 7.8e-4 at dt = T_c / 2000 (measured 3.0e-4 signed, 1.5e-4
// clipped), where the rules are 0.029 apart. The force duration is measured as the last step
// with a contact force: up to one step before the end, and the discrete start (the first force
// acts at t = dt) shifts the contact by up to one more, so within 2 dt.
TEST(LawChoices, ClippedNormalForceMatchesTheDampedLinearClosedForm) {
    const double R = 0.05, m = 10.0, E = 3e5, nu = 0.3, gamma = 10.0, v0 = 1.0;
    const double k = 4.0 / 3.0 * (E / (2.0 * (1.0 - nu * nu))) * R, w0 = std::sqrt(k / m);
    const auto exact_signed = validation::linear_impact_signed(w0, gamma);
    const auto exact_clipped = validation::linear_impact_clipped(w0, gamma);
    for (auto rule : {NormalForceRule::signed_force, NormalForceRule::clipped}) {
        const auto exact = rule == NormalForceRule::clipped ? exact_clipped : exact_signed;
        WorldConfig cfg;
        cfg.integrator = IntegratorKind::velocity_verlet;
        cfg.law = {NormalModel::hooke, TangentialModel::none};
        cfg.law.normal_force = rule;
        cfg.dt = exact_signed.force_duration / 2000.0;
        World w(cfg);
        MaterialDef mat;
        mat.name = "table1";
        mat.youngs_modulus = E;
        mat.poisson_ratio = nu;
        mat.gamma_n = gamma;
        mat.density = m / (4.0 / 3.0 * M_PI * R * R * R);
        const int id = w.add_material(mat);
        w.add_wall(WallDef::plane(0, 0, 1, 0, id));
        ParticleDef p;
        p.radius = R;
        p.material = id;
        p.position = {0, 0, R};  // touching
        p.velocity = {0, 0, -v0};
        w.add_particle(p);
        double last_force = 0, min_normal = 0;
        for (int s = 0; s < 3000; ++s) {
            w.step();
            if (norm(w.particles().force[0]) > 0) last_force = w.time();
            for (double f : w.contacts().normal_force) min_normal = std::min(min_normal, f);
        }
        const double e = w.particles().velocity[0].z / v0;
        const std::string what = to_string(rule);
        EXPECT_NEAR(e, exact.restitution, gamma * cfg.dt * (1.0 + exact.restitution)) << what;
        EXPECT_NEAR(last_force, exact.force_duration, 2.0 * cfg.dt) << what;
        if (rule == NormalForceRule::clipped) EXPECT_EQ(min_normal, 0.0) << "never attractive";
        else EXPECT_LT(min_normal, 0.0) << "attractive near separation";
        std::printf("%s: e = %.6f (closed form %.6f), force for %.6f s (closed form %.6f s)\n", what.c_str(), e,
                    exact.restitution, last_force, exact.force_duration);
    }
    EXPECT_GT(exact_clipped.restitution - exact_signed.restitution, 0.02);
}

// A stuck contact under a prescribed slip at constant overlap, for each stiffness choice: the
// choice goes the way a run's does (LawChoice -> law_parameters -> MaterialTable -> PairParams),
// the slip v_t dt is added step by step with no damping and friction far from its limit, so
// the closed form is F_t = -k_t delta with delta = N v_t dt:
//   kohring_mindlin: k_t = 16/3 G* a; mindlin: 8 G* a; constant: k_t as given, a-independent.
// a = sqrt(R h) = 1e-3 m with R = 0.01 m, h = 1e-4 m; G* from E = 1e6 Pa, nu = 0.25 on itself:
// G = E / (2 (1 + nu)) = 4e5 Pa, G* = G / (2 (2 - nu)) = 114285.7 Pa. Asserted to 1e-12 relative
// (the sum of N equal increments rounds at 1e-16 per step). A wrong prefactor fails by 50 %.
TEST(LawChoices, TangentialStiffnessOfAStuckContact) {
    const double a = 1e-3, g_star = 4e5 / (2.0 * 1.75), k_const = 1234.5;
    struct Case {
        TangentialStiffness stiffness;
        double expected_kt;
    };
    for (const Case& k : {Case{TangentialStiffness::kohring_mindlin, 16.0 / 3.0 * g_star * a},
                          Case{TangentialStiffness::mindlin, 8.0 * g_star * a},
                          Case{TangentialStiffness::constant, k_const}}) {
        LawChoice choice;
        choice.tangential_stiffness = k.stiffness;
        choice.tangential_stiffness_value = k_const;
        MaterialTable table;
        MaterialDef m;
        m.name = "grain";
        m.youngs_modulus = 1e6;
        m.poisson_ratio = 0.25;
        m.friction = 1e3;  // stays stuck
        table.add(m);
        table.set_law_parameters(law_parameters(choice));
        const PairParams& p = table.pair(0, 0);
        EXPECT_NEAR(p.g_eff, g_star, 1e-9);
        ContactKinematics c = hand_contact(0.02 * kT1);  // slip 0.02 m/s along t1, no normal velocity
        Vec3 delta;
        const double dt = 1e-5;
        const int steps = 50;
        ContactForce f;
        with_law(choice, [&](auto law) {
            for (int s = 0; s < steps; ++s) f = decltype(law)::evaluate(p, c, delta, dt);
        });
        EXPECT_FALSE(f.sliding);
        const Vec3 ft = f.force - f.normal * kN;
        const double d = steps * 0.02 * dt;
        EXPECT_NEAR(norm(delta), d, 1e-12 * d);
        EXPECT_NEAR(dot(ft, kT1), -k.expected_kt * d, 1e-12 * k.expected_kt * d) << to_string(k.stiffness);
        EXPECT_NEAR(dot(ft, kT2), 0.0, 1e-15);
        // a constant spring does not depend on the overlap; Mindlin's grows with a = sqrt(R h)
        c.overlap *= 4.0;
        c.contact_radius *= 2.0;
        Vec3 same = delta;
        const auto g = with_law(choice, [&](auto law) { return decltype(law)::evaluate(p, c, same, 0.0); });
        const double scale = k.stiffness == TangentialStiffness::constant ? 1.0 : 2.0;
        EXPECT_NEAR(dot(g.force - g.normal * kN, kT1), -scale * k.expected_kt * d, 1e-12 * k.expected_kt * d);
    }
    // the World applies its choice to its material table
    WorldConfig cfg;
    cfg.law.tangential_stiffness = TangentialStiffness::mindlin;
    World w(cfg);
    MaterialDef m;
    m.name = "grain";
    m.youngs_modulus = 1e6;
    m.density = 1000;
    w.add_material(m);
    EXPECT_EQ(w.materials().pair(0, 0).kt_factor, 8.0);
    // a constant spring must be given
    LawChoice bad;
    bad.tangential_stiffness = TangentialStiffness::constant;
    EXPECT_THROW(law_parameters(bad), std::invalid_argument);
}

// The [contact] keys, from a file and from --set (which must work without a [contact] table),
// recorded in the resolved scenario that run.json holds; wrong combinations refused.
TEST(LawChoices, ScenarioContactKeys) {
    const std::string base = R"(
[simulation]
dt = 1e-5
duration = 0.01
[materials.grain]
E = 1e7
density = 2500.0
[[particles]]
kind = "list"
material = "grain"
positions = [[0.0, 0.0, 0.01]]
radius = 0.005
)";
    const auto defaults = io::parse_scenario(base, "case.toml");
    EXPECT_EQ(defaults.world.law.sliding, SlidingRule::slip_velocity);
    EXPECT_EQ(defaults.world.law.normal_force, NormalForceRule::signed_force);
    EXPECT_EQ(defaults.world.law.lever_arm, LeverArmRule::reduced);
    EXPECT_EQ(defaults.world.law.tangential_stiffness, TangentialStiffness::kohring_mindlin);

    const auto set = io::parse_scenario(base, "case.toml",
                                        {"contact.sliding=spring_direction", "contact.normal_force=clipped",
                                         "contact.lever_arm=radius", "contact.tangential_stiffness=constant",
                                         "contact.k_t=2500"});
    EXPECT_EQ(set.world.law.sliding, SlidingRule::spring_direction);
    EXPECT_EQ(set.world.law.normal_force, NormalForceRule::clipped);
    EXPECT_EQ(set.world.law.lever_arm, LeverArmRule::radius);
    EXPECT_EQ(set.world.law.tangential_stiffness, TangentialStiffness::constant);
    EXPECT_EQ(set.world.law.tangential_stiffness_value, 2500.0);
    const toml::table set_resolved = toml::parse(set.resolved);
    const auto* contact = set_resolved["contact"].as_table();
    ASSERT_NE(contact, nullptr);
    EXPECT_EQ(contact->get("sliding")->value<std::string>(), "spring_direction");
    EXPECT_EQ(contact->get("tangential")->value<std::string>(), "kohring_mindlin");  // defaults recorded too

    EXPECT_THROW(io::parse_scenario(base, "case.toml", {"contact.sliding=spring"}), std::exception);
    EXPECT_THROW(io::parse_scenario(base, "case.toml", {"contact.tangential_stiffness=constant"}), std::exception);
    EXPECT_THROW(io::parse_scenario(base, "case.toml", {"contact.k_t=100"}), std::exception);
    EXPECT_THROW(io::parse_scenario(base, "case.toml", {"contact.tangential_stiffness=constant", "contact.k_t=-1"}),
                 std::exception);
}

// ---------------------------------------------------------------------------------------------
// Restitution input (docs/models.md "Restitution input"): e given instead of gamma_n.

namespace {

struct HeadOn {
    double e_measured;  // -v_after / v_before along the line of centres
    double dt;
};

// A head-on impact through the World at speed v: a sphere of radius r1 on a plane wall
// (r2 <= 0) or on a second sphere of radius r2 at rest, of the same material (restitution e);
// the law as `law` says, the step 1 / steps_per_contact of the contact's duration estimate.
HeadOn world_head_on(LawChoice law, double e, double v, double r1, double r2, double steps_per_contact) {
    const double E = 1e7, nu = 0.3, rho = 2500.0;
    law.restitution_input = true;
    MaterialDef mat;
    mat.name = "grain";
    mat.youngs_modulus = E;
    mat.poisson_ratio = nu;
    mat.restitution = e;
    mat.density = rho;
    MaterialTable t;
    t.set_law_parameters(law_parameters(law));
    t.add(mat);
    const double m1 = rho * 4.0 / 3.0 * M_PI * r1 * r1 * r1;
    const double m2 = r2 > 0 ? rho * 4.0 / 3.0 * M_PI * r2 * r2 * r2 : 0.0;
    const double r_eff = r2 > 0 ? r1 * r2 / (r1 + r2) : r1, m_eff = r2 > 0 ? m1 * m2 / (m1 + m2) : m1;
    const double tc = law.normal == NormalModel::hooke ? hooke_collision_time(t.pair(0, 0), r_eff, m_eff)
                                                       : hertz_collision_time(t.pair(0, 0), r_eff, m_eff, v);
    WorldConfig cfg;
    cfg.integrator = IntegratorKind::velocity_verlet;
    cfg.law = law;
    cfg.dt = tc / steps_per_contact;
    cfg.gravity = {0, 0, 0};
    World w(cfg);
    const int id = w.add_material(mat);
    ParticleDef p;
    p.radius = r1;
    p.material = id;
    p.velocity = {0, 0, -v};
    if (r2 > 0) {
        ParticleDef q;
        q.radius = r2;
        q.material = id;
        q.position = {0, 0, 0};
        w.add_particle(q);
        p.position = {0, 0, r1 + r2};  // touching
    } else {
        w.add_wall(WallDef::plane(0, 0, 1, 0, id));
        p.position = {0, 0, r1};
    }
    w.add_particle(p);
    const int steps = static_cast<int>(3.0 * steps_per_contact);
    for (int s = 0; s < steps; ++s) w.step();
    EXPECT_EQ(w.contact_stats().contacts(), 0u) << "the contact should be over";
    const auto& vel = w.particles().velocity;
    const double rel = r2 > 0 ? vel[1].z - vel[0].z : vel[0].z;
    return {rel / v, cfg.dt};
}

}  // namespace

// The inverse of the damped linear contact's closed forms: zeta from e, then e from zeta by
// validation/linear_contact_solution (written independently, as the forward solution), to
// 1e-12. The clipped inverse is a bisection on restitution.cpp's own closed form, which is
// checked against the validation one as well; using the signed inverse for a clipped contact
// would be 0.03 off, and the range limit exp(-2) is refused.
TEST(Restitution, HookeInverseMatchesTheClosedForms) {
    const double w0 = 33.15;
    for (double e : {0.15, 0.3, 0.5, 0.6192, 0.8, 0.95, 0.999}) {
        const double zs = hooke_damping_ratio(e, false);
        EXPECT_NEAR(validation::linear_impact_signed(w0, 2.0 * zs * w0).restitution, e, 1e-12) << e;
        const double zc = hooke_damping_ratio(e, true);
        EXPECT_NEAR(validation::linear_impact_clipped(w0, 2.0 * zc * w0).restitution, e, 1e-12) << e;
        EXPECT_NEAR(hooke_restitution_clipped(zc), validation::linear_impact_clipped(1.0, 2.0 * zc).restitution, 1e-14);
        EXPECT_GT(zc, zs) << "the clipped contact needs more damping for the same e";
    }
    EXPECT_EQ(hooke_damping_ratio(1.0, false), 0.0);
    EXPECT_THROW(hooke_damping_ratio(0.1, true), std::invalid_argument);
    EXPECT_THROW(hooke_damping_ratio(0.0, false), std::invalid_argument);
    EXPECT_THROW(hooke_damping_ratio(1.1, false), std::invalid_argument);
}

// Hooke with e through the World, signed and clipped, on a wall and between two unlike spheres
// (radii 1 : 3, so k_n / m_ij differs from the wall's: a per-material gamma_n would give one of
// them a wrong e). Tolerance as the closed-form test above: the damping force jumps at first
// contact (and, signed, at separation), so |e - e_exact| <= gamma dt (1 + e) with
// gamma = 2 zeta w0 = 2 zeta pi / T_c, i.e. 2 zeta pi (1 + e) / 2000 = 7.6e-4 (signed) at
// T_c / 2000; the clipped and signed rules are 0.03 apart at this e.
TEST(Restitution, HookeWithEThroughTheWorld) {
    const double e = 0.6;
    for (auto rule : {NormalForceRule::signed_force, NormalForceRule::clipped}) {
        LawChoice law{NormalModel::hooke, TangentialModel::none};
        law.normal_force = rule;
        const bool clipped = rule == NormalForceRule::clipped;
        const double zeta = hooke_damping_ratio(e, clipped);
        const double tol = 2.0 * zeta * M_PI * (1.0 + e) / 2000.0;
        for (double r2 : {0.0, 0.015}) {
            const auto r = world_head_on(law, e, 0.5, 0.005, r2, 2000.0);
            EXPECT_NEAR(r.e_measured, e, tol) << to_string(rule) << (r2 > 0 ? ", two spheres" : ", wall");
            std::printf("hooke %s %s: e = %.6f (input %.6f, tolerance %.2g)\n", to_string(rule).c_str(),
                        r2 > 0 ? "pair" : "wall", r.e_measured, e, tol);
        }
    }
}

// Tsuji's damping (LAMMPS `damping tsuji`) with Hertz: e must not depend on the impact speed.
// Over two decades (0.05 to 5 m/s) the rebound differs from speed to speed only by the time
// step's error (T_c / 2000; the damping force starts and ends at zero here, h^(1/4)), asserted
// to 1e-4; against the input it is off by the fit: LAMMPS documents the polynomial without an
// error bound, we measured |e_fit - e| <= 3e-4 for e in [0.3, 0.9] (an RK4 solution of the
// dimensionless impact), and assert 1e-3. Without LAMMPS's sqrt(2) e = 0.7 would come out 0.78.
TEST(Restitution, TsujiRestitutionDoesNotDependOnSpeedForHertz) {
    for (double e : {0.3, 0.7, 0.9}) {
        LawChoice law{NormalModel::hertz, TangentialModel::none};
        law.damping = DampingRule::tsuji;
        double lo = 2, hi = -1;
        for (double v : {0.05, 0.5, 5.0}) {
            const auto r = world_head_on(law, e, v, 0.005, 0.0, 2000.0);
            lo = std::min(lo, r.e_measured);
            hi = std::max(hi, r.e_measured);
            EXPECT_NEAR(r.e_measured, e, 1e-3) << "v = " << v;
            std::printf("tsuji e = %.2f at %g m/s: %.6f\n", e, v, r.e_measured);
        }
        EXPECT_LT(hi - lo, 1e-4) << "e = " << e;
    }
    // two unlike spheres rebound with the same e
    LawChoice law{NormalModel::hertz, TangentialModel::none};
    law.damping = DampingRule::tsuji;
    EXPECT_NEAR(world_head_on(law, 0.7, 0.5, 0.005, 0.015, 2000.0).e_measured,
                world_head_on(law, 0.7, 0.5, 0.005, 0.0, 2000.0).e_measured, 1e-4);
}

// Hertz with the paper's constant gamma_n, calibrated from e at a speed: the calibration's own
// ODE against the restitution it gives (1e-9), then through the World. At the calibration speed
// e matches the input within the dashpot's jump at first contact, gamma_n dt (1 + e) (a few
// 1e-4 at T_c / 4000); at 10 times the speed the same gamma_n gives the self-similar prediction
// e(g 10^(-1/5)), which is larger than the input (0.80 for 0.7), as it must be for a constant
// gamma_n; for two unlike spheres, and with the clipped force, the calibration gives e too.
TEST(Restitution, HertzCalibratedGammaMatchesAtTheCalibrationSpeedOnly) {
    for (bool clipped : {false, true}) {
        for (double e : {0.3, 0.7, 0.95}) {
            const double g = hertz_damping(e, clipped);
            EXPECT_NEAR(hertz_restitution(g, clipped), e, 1e-9) << e;
        }
    }
    EXPECT_NEAR(hertz_restitution(0.0, false), 1.0, 1e-9) << "an elastic impact rebounds at its speed";
    const double e = 0.7, v = 0.5;
    LawChoice law{NormalModel::hertz, TangentialModel::none};
    law.calibration_speed = v;
    const double g = hertz_damping(e, false);
    const double tol = 2e-3 * g * (1.0 + e);  // gamma_n dt = g dt / T, T_c = 3.22 T: dt / T < 1e-3
    const auto at = world_head_on(law, e, v, 0.005, 0.0, 4000.0);
    EXPECT_NEAR(at.e_measured, e, tol);
    const auto pair = world_head_on(law, e, v, 0.005, 0.015, 4000.0);
    EXPECT_NEAR(pair.e_measured, e, tol);
    const auto fast = world_head_on(law, e, 10.0 * v, 0.005, 0.0, 4000.0);
    const double predicted = hertz_restitution(g * std::pow(10.0, -0.2), false);
    EXPECT_NEAR(fast.e_measured, predicted, tol);
    EXPECT_GT(fast.e_measured - e, 0.05) << "a constant gamma_n rebounds more at a higher speed";
    // the clipped force has its own calibration (it needs more damping for the same e)
    LawChoice clipped = law;
    clipped.normal_force = NormalForceRule::clipped;
    EXPECT_GT(hertz_damping(e, true), g);
    EXPECT_NEAR(world_head_on(clipped, e, v, 0.005, 0.0, 4000.0).e_measured, e, tol) << "clipped";
    std::printf("hertz calibrated at %g m/s: e = %.6f (wall), %.6f (pair); at %g m/s %.6f (predicted %.6f)\n", v,
                at.e_measured, pair.e_measured, 10 * v, fast.e_measured, predicted);
}

// Low restitutions (issue: e <= 0.03 hung `check` for minutes). A signed Hertz contact damped
// beyond g_c = 1.12 creeps and never separates (e = 0, found by the invariant region of
// restitution.cpp, not by running to the time cap); below that the calibration reaches e down
// to 1e-6 with the signed force (1e-6 relative: the bisection's own accuracy is far finer, the
// check is the one hertz_damping applies), and e beyond reach is refused, naming the remedy.
TEST(Restitution, HertzCalibrationOfLowRestitutionsEnds) {
    EXPECT_EQ(hertz_restitution(1.5, false), 0.0) << "a creeping contact never separates";
    EXPECT_EQ(hertz_restitution(40.0, false), 0.0);
    EXPECT_GT(hertz_restitution(1.1, false), 0.0);
    for (bool clipped : {false, true}) {
        for (double e : {0.03, 0.01, 1e-3, 1e-6}) {
            const double g = hertz_damping(e, clipped);
            EXPECT_NEAR(hertz_restitution(g, clipped), e, 1e-6 * e) << e << " clipped " << clipped;
        }
        try {
            hertz_damping(1e-300, clipped);
            ADD_FAILURE() << "e = 1e-300 accepted";
        } catch (const std::invalid_argument& error) {
            EXPECT_NE(std::string(error.what()).find("as low as 1e-300"), std::string::npos) << error.what();
        }
    }
}

// The material table: e and pair overrides mixed as documented, wrong combinations refused.
TEST(Restitution, MaterialTableMixesE) {
    auto material = [](const std::string& name, double e) {
        MaterialDef m;
        m.name = name;
        m.youngs_modulus = 1e7;
        m.density = 1000;
        m.restitution = e;
        return m;
    };
    LawChoice choice;
    choice.normal = NormalModel::hooke;
    choice.restitution_input = true;
    MaterialTable t;
    t.set_law_parameters(law_parameters(choice));
    auto glass = material("glass", 0.9);
    glass.pair_restitution.push_back({"steel", 0.5});
    t.add(glass);
    t.add(material("steel", 0.4));
    t.add(material("rubber", 0.8));
    EXPECT_EQ(t.pair(0, 0).restitution, 0.9);
    EXPECT_EQ(t.pair(0, 1).restitution, 0.5);  // the pair's own
    EXPECT_EQ(t.pair(1, 0).restitution, 0.5);
    EXPECT_NEAR(t.pair(1, 2).restitution, std::sqrt(0.4 * 0.8), 1e-15);
    EXPECT_NEAR(t.pair(0, 1).damping_alpha, 2.0 * hooke_damping_ratio(0.5, false), 1e-15);
    // tsuji takes alpha from LAMMPS's polynomial
    choice.damping = DampingRule::tsuji;
    t.set_law_parameters(law_parameters(choice));
    EXPECT_NEAR(t.pair(2, 2).damping_alpha, std::sqrt(2.0) * (1.2728 - 4.2783 * 0.8 + 11.087 * 0.64 - 22.348 * 0.512 +
                                                              27.467 * 0.4096 - 18.022 * 0.32768 + 4.8218 * 0.262144),
                1e-12);
    // Hertz's calibrated number follows the calibration speed as v^(1/5) (not a cached value)
    LawChoice hertz;
    hertz.restitution_input = true;
    hertz.calibration_speed = 1.0;
    t.set_law_parameters(law_parameters(hertz));
    const double alpha1 = t.pair(2, 2).damping_alpha;
    EXPECT_NEAR(alpha1, hertz_damping(0.8, false), 1e-15);
    hertz.calibration_speed = 32.0;
    t.set_law_parameters(law_parameters(hertz));
    EXPECT_NEAR(t.pair(2, 2).damping_alpha, 2.0 * alpha1, 1e-14);
    // e with gamma_n, e without restitution input, a material without e among others with it
    auto both = material("both", 0.5);
    both.gamma_n = 3.0;
    EXPECT_THROW(t.add(both), std::invalid_argument);
    MaterialTable plain;
    EXPECT_THROW(plain.add(material("glass", 0.9)), std::invalid_argument);
    EXPECT_THROW(t.add(material("none", -1.0)), std::invalid_argument);
}

// The scenario keys: e per material, [materials.A.pairs.B] e, contact.damping; errors name the key.
TEST(Restitution, ScenarioKeys) {
    const std::string head = R"(
[simulation]
dt = 1e-5
duration = 0.01
impact_speed = 2.0
[[particles]]
kind = "list"
material = "glass"
positions = [[0.0, 0.0, 0.01]]
radius = 0.005
)";
    const std::string mats = R"(
[materials.glass]
E = 1e7
density = 2500.0
e = 0.9
[materials.glass.pairs.steel]
e = 0.6
[materials.steel]
E = 2e11
density = 7800.0
e = 0.8
)";
    const auto s = io::parse_scenario(head + mats, "case.toml");
    EXPECT_TRUE(s.world.law.restitution_input);
    EXPECT_EQ(s.world.law.calibration_speed, 2.0);
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[0].restitution, 0.9);
    EXPECT_EQ(s.materials[0].gamma_n, 0.0);
    ASSERT_EQ(s.materials[0].pair_restitution.size(), 1u);
    EXPECT_EQ(s.materials[0].pair_restitution[0].partner, "steel");
    // the resolved scenario holds e, not gamma_n, so that it parses again (resume)
    const toml::table resolved = toml::parse(s.resolved);
    const auto* glass = resolved["materials"]["glass"].as_table();
    ASSERT_NE(glass, nullptr);
    EXPECT_TRUE(glass->contains("e"));
    EXPECT_FALSE(glass->contains("gamma_n"));
    const auto tsuji = io::parse_scenario(head + mats, "case.toml", {"contact.damping=tsuji"});
    EXPECT_EQ(tsuji.world.law.damping, DampingRule::tsuji);
    // defaults: no e, viscous, no restitution input
    const std::string plain = head + "[materials.glass]\nE = 1e7\ndensity = 2500.0\ngamma_n = 5.0\n";
    const auto d = io::parse_scenario(plain, "case.toml");
    EXPECT_FALSE(d.world.law.restitution_input);
    EXPECT_EQ(d.world.law.damping, DampingRule::viscous);
    const auto message = [&](const std::string& text, std::vector<std::string> set = {}) {
        try {
            io::parse_scenario(text, "case.toml", set);
        } catch (const std::exception& ex) {
            return std::string(ex.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message(plain, {"materials.glass.e=0.5"}).find("materials.glass.e"), std::string::npos)
        << message(plain, {"materials.glass.e=0.5"});
    EXPECT_NE(message(plain, {"contact.damping=tsuji"}).find("gamma_n"), std::string::npos);
    EXPECT_NE(message(head + mats, {"materials.glass.pairs.steel.e=1.5"}).find("e"), std::string::npos);
    EXPECT_NE(message(head + mats, {"materials.glass.pairs.stel.e=0.5"}).find("did you mean"), std::string::npos)
        << message(head + mats, {"materials.glass.pairs.stel.e=0.5"});
    EXPECT_NE(message(head + mats + "[materials.steel.pairs.glass]\ne = 0.6\n").find("give it once"),
              std::string::npos);
    EXPECT_NE(message(head + mats + "[materials.wood]\nE = 1e9\ndensity = 700.0\n").find("materials.wood.e"),
              std::string::npos)
        << message(head + mats + "[materials.wood]\nE = 1e9\ndensity = 700.0\n");
}
