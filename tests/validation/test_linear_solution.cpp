// The closed-form reference used by the validation tests must itself be right: it is checked
// against the undamped textbook solution and against its own differential equation.
#include <gtest/gtest.h>

#include <cmath>

#include "demmat/validation/linear_contact_solution.hpp"

using demmat::validation::LinearContactSolution;

TEST(LinearContactSolution, UndampedIsHalfASine) {
    const double w0 = 30.0, v = 1.3;
    LinearContactSolution s(w0, 0.0, 0.0, v, 1.0);
    for (double t = 0; t < M_PI / w0; t += 1e-3) EXPECT_NEAR(s.overlap(t), v / w0 * std::sin(w0 * t), 1e-12);
    EXPECT_NEAR(s.first_contact_end(), M_PI / w0, 1e-12);
    EXPECT_NEAR(s.first_rebound_speed(), v, 1e-10);
    EXPECT_NEAR(s.overlap(0.5), -v * (0.5 - M_PI / w0), 1e-10);  // free flight afterwards
}

TEST(LinearContactSolution, SatisfiesItsEquationWithDampingAndGravity) {
    const double w0 = 33.0, gamma = 10.0, g = 9.81, v = 1.0;
    LinearContactSolution s(w0, gamma, g, v, 1.0);
    const double h = 1e-5;
    for (double t = 0.01; t < 0.6; t += 0.013) {
        const double acc = (s.overlap(t + h) - 2 * s.overlap(t) + s.overlap(t - h)) / (h * h);
        const double x = s.overlap(t), u = s.overlap_rate(t);
        if (std::abs(x) < 1e-4) continue;  // skip the instants where the force law switches
        const double expected = x > 0 ? -w0 * w0 * x - gamma * u + g : g;
        EXPECT_NEAR(acc, expected, 1e-3 * (1 + std::abs(expected))) << "t = " << t;
    }
    // after the rebound the body flies up and lands again under gravity
    const double te = s.first_contact_end(), ve = s.first_rebound_speed();
    EXPECT_GT(ve, 0);
    EXPECT_NEAR(s.overlap(te + ve / g), -0.5 * ve * ve / g, 1e-9);
}

// The closed forms of one damped linear impact (linear_impact_signed / _clipped) against the
// piecewise solution above (signed force) and against a direct RK4 integration of
// h'' = -w0^2 h - gamma h' stopped where the repulsive force w0^2 h + gamma h' reaches zero
// (clipped force). RK4 at 1e-6 of the period is accurate to ~1e-20 per step; the end is found
// by linear interpolation of the force between steps, an error of order (step)^2 in time,
// far below the asserted 1e-9.
TEST(LinearContactSolution, ImpactClosedFormsSignedAndClipped) {
    using demmat::validation::linear_impact_clipped;
    using demmat::validation::linear_impact_signed;
    const double w0 = 33.0, v = 1.0;
    // gamma / w0 from light damping past 2 beta^2 = w0^2 (beta = w0 / sqrt 2), where the
    // arctangent changes quadrant
    for (double gamma : {1.0, 10.0, 30.0, 50.0, 60.0}) {
        const auto signed_impact = linear_impact_signed(w0, gamma);
        LinearContactSolution s(w0, gamma, 0.0, v, 1.0);
        EXPECT_NEAR(signed_impact.force_duration, s.first_contact_end(), 1e-12) << gamma;
        EXPECT_NEAR(signed_impact.restitution, s.first_rebound_speed() / v, 1e-10) << gamma;

        double h = 0, u = v, t = 0;
        const double dt = 1e-6 * 2 * M_PI / w0;
        const auto acc = [&](double hh, double uu) { return -w0 * w0 * hh - gamma * uu; };
        double force = gamma * u;  // w0^2 h + gamma h'
        while (true) {
            const double k1h = u, k1u = acc(h, u);
            const double k2h = u + 0.5 * dt * k1u, k2u = acc(h + 0.5 * dt * k1h, u + 0.5 * dt * k1u);
            const double k3h = u + 0.5 * dt * k2u, k3u = acc(h + 0.5 * dt * k2h, u + 0.5 * dt * k2u);
            const double k4h = u + dt * k3u, k4u = acc(h + dt * k3h, u + dt * k3u);
            const double hn = h + dt / 6 * (k1h + 2 * k2h + 2 * k3h + k4h);
            const double un = u + dt / 6 * (k1u + 2 * k2u + 2 * k3u + k4u);
            const double fn = w0 * w0 * hn + gamma * un;
            if (fn <= 0) {
                const double s_frac = force / (force - fn);
                const auto clipped = linear_impact_clipped(w0, gamma);
                EXPECT_NEAR(clipped.force_duration, t + s_frac * dt, 1e-9) << gamma;
                EXPECT_NEAR(clipped.restitution, -(u + s_frac * (un - u)) / v, 1e-9) << gamma;
                EXPECT_GT(hn, 0.0) << "the force ends before the overlap does";
                EXPECT_GT(clipped.restitution, signed_impact.restitution) << gamma;
                EXPECT_LT(clipped.force_duration, signed_impact.force_duration) << gamma;
                break;
            }
            h = hn;
            u = un;
            t += dt;
            force = fn;
        }
    }
}
