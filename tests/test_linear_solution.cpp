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
