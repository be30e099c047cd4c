// Gear's 5th-order predictor-corrector on a smooth problem: a sphere resting on a Hooke wall
// under gravity, with normal damping, oscillating about its equilibrium without ever leaving
// contact, so the force is linear and smooth in position and velocity:
//   z'' = -w0^2 (z - z_eq) - gamma z'   (eqs 19-22 with alpha = 1)
// With the scaled derivatives b3..b5 started from the exact solution, the global errors of
// position and velocity converge at a high order (measured about 5 and 4): the corrector
// Verlet, with its second-order velocity estimate for the dampers, is second order in both
// (measured 2.12 and 2.01; with the half-step velocity LAMMPS uses it was 1.03). The corrector
// coefficients barely change the order on a smooth problem, so one Gear step is also checked
// against eqs 33-41 written out independently here.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "demmat/integrate/gear5.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

struct Errors {
    double position, velocity;
};

// Errors of z and z' at t = 2 periods for `steps_per_period`.
Errors smooth_error(IntegratorKind scheme, double steps_per_period) {
    const double R = 0.05, m = 10.0, g = 9.81, E = 3e5, nu = 0.3, gamma = 10.0;
    const double k = 4.0 / 3.0 * E / (2 * (1 - nu * nu)) * R;  // Hooke, wall case
    const double w0 = std::sqrt(k / m), wd = std::sqrt(w0 * w0 - 0.25 * gamma * gamma), period = 2 * M_PI / wd;
    const double h_eq = m * g / k, amplitude = 0.3 * h_eq;    // never leaves contact
    WorldConfig cfg;
    cfg.dt = period / steps_per_period;
    cfg.gravity = {0, 0, -g};
    cfg.law = {NormalModel::hooke, TangentialModel::none};
    cfg.integrator = scheme;
    World world(cfg);
    MaterialDef mat;
    mat.name = "table1";
    mat.youngs_modulus = E;
    mat.poisson_ratio = nu;
    mat.gamma_n = gamma;
    const int id = world.add_material(mat);
    world.add_wall(WallDef::plane(0, 0, 1, 0, id));
    ParticleDef p;
    p.position = {0, 0, R - h_eq};
    p.radius = R;
    p.material = id;
    p.mass = m;
    world.add_particle(p);
    world.step();  // the first step sets the integrator up; restart from the exact state after it
    auto& s = world.particles();
    const double t1 = world.time(), dt = cfg.dt;
    // z - z_eq = Im(A exp(lambda t)), lambda = -gamma/2 + i w_d: the n-th derivative is Im(A lambda^n exp(lambda t))
    const std::complex<double> lambda(-0.5 * gamma, wd);
    const auto exact = [&](int n, double t) { return (amplitude * std::pow(lambda, n) * std::exp(lambda * t)).imag(); };
    s.position[0].z = R - h_eq + exact(0, t1);
    s.velocity[0].z = exact(1, t1);
    s.acceleration[0].z = exact(2, t1);
    if (s.has_gear_state()) {
        s.b3[0].z = exact(3, t1) * dt * dt * dt / 6.0;
        s.b4[0].z = exact(4, t1) * std::pow(dt, 4) / 24.0;
        s.b5[0].z = exact(5, t1) * std::pow(dt, 5) / 120.0;
    }
    world.run(static_cast<std::uint64_t>(std::llround(2 * steps_per_period)) - 1);
    return {std::abs(s.position[0].z - (R - h_eq + exact(0, world.time()))),
            std::abs(s.velocity[0].z - exact(1, world.time()))};
}

struct Orders {
    double position, velocity;
};

Orders order(IntegratorKind scheme) {
    const auto a = smooth_error(scheme, 40), b = smooth_error(scheme, 80);
    return {std::log2(a.position / b.position), std::log2(a.velocity / b.velocity)};
}

}  // namespace

// Measured: Gear 5.37 (position) and 4.89 (velocity); asserted >= 3.5.
TEST(IntegratorOrders, SmoothDampedOscillation) {
    const auto gear = order(IntegratorKind::gear5), verlet = order(IntegratorKind::velocity_verlet);
    EXPECT_GE(gear.position, 3.5) << "Gear's order in position on a smooth force";
    EXPECT_GE(gear.velocity, 3.5) << "Gear's order in velocity on a smooth force";
    EXPECT_NEAR(verlet.position, 2.0, 0.25);
    EXPECT_NEAR(verlet.velocity, 2.0, 0.25);
    // at 40 steps per period Gear's position error is 84 times below Verlet's; asserted 20 times
    EXPECT_LT(smooth_error(IntegratorKind::gear5, 40).position,
              smooth_error(IntegratorKind::velocity_verlet, 40).position / 20);
}

// One predictor-corrector step against eqs 33-41 typed out from PAPER.md, for translation and
// rotation, with a force that depends on the predicted position and velocity.
TEST(IntegratorOrders, OneGearStepFollowsEquations33To41) {
    ParticleStore p;
    p.append(0, 0.1, 2.0, 0, {0.3, -0.2, 0.1}, {1.5, 0.5, -0.25}, {2.0, -1.0, 0.5});
    Gear5 gear;
    gear.prepare(p);
    const double dt = 1e-3;
    p.acceleration[0] = {-3.0, 0.7, 9.0};
    p.b3[0] = {1e-6, -2e-6, 3e-7};
    p.b4[0] = {4e-9, 5e-9, -6e-9};
    p.b5[0] = {7e-12, -8e-12, 9e-12};
    p.angular_acceleration[0] = {10.0, -20.0, 5.0};
    p.rot_b3[0] = {2e-6, 1e-6, -1e-6};
    p.rot_b4[0] = {-3e-9, 2e-9, 1e-9};
    p.rot_b5[0] = {1e-12, 1e-12, -2e-12};
    const ParticleStore before = p;
    gear.begin_step(p, dt);
    // forces at the predicted state (eq 39)
    const auto force = [](const Vec3& x, const Vec3& v) { return -50.0 * x - 3.0 * v; };
    p.force[0] = force(p.position[0], p.velocity[0]);
    p.torque[0] = -0.01 * p.angular_velocity[0];
    gear.end_step(p, dt);

    const double c[6] = {3.0 / 16, 251.0 / 360, 1.0, 11.0 / 18, 1.0 / 6, 1.0 / 60};
    const auto expect = [&](Vec3 x, Vec3 v, Vec3 a, Vec3 b3, Vec3 b4, Vec3 b5, auto corrected_acceleration,
                            const Vec3* got[6]) {
        // predictor, eqs 33-38
        const Vec3 xp = x + dt * v + 0.5 * dt * dt * a + b3 + b4 + b5;
        const Vec3 vp = v + dt * a + (3.0 * b3 + 4.0 * b4 + 5.0 * b5) / dt;
        const Vec3 ap = a + (6.0 * b3 + 12.0 * b4 + 20.0 * b5) / (dt * dt);
        const Vec3 b3p = b3 + 4.0 * b4 + 10.0 * b5, b4p = b4 + 5.0 * b5, b5p = b5;
        // corrector, eqs 40-41
        const Vec3 da = corrected_acceleration(xp, vp) - ap;
        const Vec3 want[6] = {xp + c[0] * da * dt * dt / 2, vp + c[1] * da * dt / 2, ap + c[2] * da,
                              b3p + c[3] * da * dt * dt / 2, b4p + c[4] * da * dt * dt / 2, b5p + c[5] * da * dt * dt / 2};
        for (int k = 0; k < 6; ++k)
            for (int axis = 0; axis < 3; ++axis)
                EXPECT_NEAR((*got[k])[axis], want[k][axis], 1e-13 * (1 + std::abs(want[k][axis]))) << "term " << k;
    };
    const Vec3* translation[6] = {&p.position[0], &p.velocity[0], &p.acceleration[0], &p.b3[0], &p.b4[0], &p.b5[0]};
    expect(before.position[0], before.velocity[0], before.acceleration[0], before.b3[0], before.b4[0], before.b5[0],
           [&](const Vec3& x, const Vec3& v) { return force(x, v) / 2.0; }, translation);
    const double inertia = 0.4 * 2.0 * 0.01;
    const Vec3* rotation[6] = {&p.rotation[0], &p.angular_velocity[0], &p.angular_acceleration[0],
                               &p.rot_b3[0],   &p.rot_b4[0],          &p.rot_b5[0]};
    expect(before.rotation[0], before.angular_velocity[0], before.angular_acceleration[0], before.rot_b3[0],
           before.rot_b4[0], before.rot_b5[0], [&](const Vec3&, const Vec3& w) { return -0.01 * w / inertia; }, rotation);
}
