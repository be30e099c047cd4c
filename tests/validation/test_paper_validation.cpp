// The paper's validation (section 4, Tables 1-2): Tests 1-3, particle-wall and
// particle-particle, for the three integrators, against closed-form solutions (Hooke's law and
// the linear spring-dashpot) and Hertz theory. See docs/validation.md for the readings chosen.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "demmat/sim/time_step.hpp"
#include "demmat/validation/paper_tests.hpp"
#include "demmat/validation/released_reading.hpp"

using namespace demmat;
using namespace demmat::validation;

namespace {

constexpr IntegratorKind kGear = IntegratorKind::gear5, kVerlet = IntegratorKind::velocity_verlet,
                         kTaylor = IntegratorKind::taylor;

double error_of(int test, Partner partner, IntegratorKind scheme, double n) {
    return run_paper_test({test, partner, scheme, n}).error;
}

// Least-squares slope of log(error) against log(dt) over dt = T_c/10 .. T_c/160.
double measured_order(int test, Partner partner, IntegratorKind scheme) {
    std::vector<double> lx, ly;
    for (double n : {10.0, 20.0, 40.0, 80.0, 160.0}) {
        lx.push_back(std::log(1.0 / n));
        ly.push_back(std::log(error_of(test, partner, scheme, n)));
    }
    const double k = static_cast<double>(lx.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
        sx += lx[i]; sy += ly[i]; sxx += lx[i] * lx[i]; sxy += lx[i] * ly[i];
    }
    return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

class PaperTest : public ::testing::TestWithParam<std::tuple<int, Partner>> {};

std::string name_of(const ::testing::TestParamInfo<PaperTest::ParamType>& info) {
    return "Test" + std::to_string(std::get<0>(info.param)) +
           (std::get<1>(info.param) == Partner::wall ? "_ParticleWall" : "_ParticleParticle");
}

}  // namespace

// Table 2's conclusion: in Test 1 Gear < Verlet < Taylor; in Tests 2 and 3 Gear and Verlet
// below Taylor. Checked at both of the paper's steps.
TEST_P(PaperTest, SchemesRankAsInTable2) {
    const auto [test, partner] = GetParam();
    for (double n : {10.0, 30.0}) {
        const double gear = error_of(test, partner, kGear, n), verlet = error_of(test, partner, kVerlet, n),
                     taylor = error_of(test, partner, kTaylor, n);
        SCOPED_TRACE("dt = T_c/" + std::to_string(n));
        if (test == 1) {
            EXPECT_LT(gear, verlet);
        }
        EXPECT_LT(verlet, taylor);
        EXPECT_LT(gear, taylor);
    }
}

// Every scheme converges: the error falls from T_c/10 to T_c/30.
TEST_P(PaperTest, ErrorFallsWithTimeStep) {
    const auto [test, partner] = GetParam();
    for (auto scheme : {kGear, kVerlet, kTaylor})
        EXPECT_LT(error_of(test, partner, scheme, 30), error_of(test, partner, scheme, 10)) << to_string(scheme);
}

INSTANTIATE_TEST_SUITE_P(Table2, PaperTest,
                         ::testing::Combine(::testing::Values(1, 2, 3), ::testing::Values(Partner::wall, Partner::particle)),
                         name_of);

// Measured order of each scheme, fitted over dt = T_c/10 .. T_c/160 with the run starting at
// first contact (docs/validation.md lists the values). Test 1 (elastic, force continuous):
// Verlet ~2 (measured 2.07), Taylor ~1 (1.04, its velocity update is explicit Euler), Gear at
// least 2 (2.01: Hooke's force has a kink at first contact, where Gear's higher derivatives
// start at zero, so it cannot reach order 5). The bounds are the theory's orders with a margin
// for a five-point fit.
TEST(ConvergenceOrder, ElasticTest1MatchesTheory) {
    for (auto partner : {Partner::wall, Partner::particle}) {
        EXPECT_NEAR(measured_order(1, partner, kVerlet), 2.0, 0.25);
        EXPECT_NEAR(measured_order(1, partner, kTaylor), 1.0, 0.15);
        EXPECT_GE(measured_order(1, partner, kGear), 1.9);
    }
}

// With damping the force jumps at the end of a contact (-gamma_n m v_n is not zero at h = 0)
// and that jump falls between grid points, so every scheme is at most first order, and where
// on the grid the contact ends scatters the five-point fit (measured: Gear 0.58, Verlet 0.52,
// Taylor 1.11 in Test 2; 1.20, 1.07, 1.13 in Test 3 at the wall: Gear's and Verlet's errors
// are smaller than Taylor's but stall between T_c/30 and T_c/80, where the end of the contact
// sits late in its step). Asserted: each converges at an order of at least 1/2 and none above
// second order.
TEST(ConvergenceOrder, DampedTestsConverge) {
    for (int test : {2, 3})
        for (auto partner : {Partner::wall, Partner::particle})
            for (auto scheme : {kGear, kVerlet, kTaylor}) {
                const double order = measured_order(test, partner, scheme);
                SCOPED_TRACE(describe({test, partner, scheme}));
                EXPECT_GE(order, 0.5);
                EXPECT_LE(order, 2.0);
            }
}

// Test 1: an elastic collision gives back the impact speed. Gear and Verlet are second order
// with a continuous force, so at T_c/100 the rebound speed is within 1e-3 of v0 (measured
// 8e-5 and 2e-6); Taylor's first-order energy error is 2.5e-3 at T_c/1000, bounded at 1e-2.
TEST(Restitution, ElasticCollisionRestoresSpeed) {
    for (auto law : {NormalModel::hooke, NormalModel::hertz})
        for (auto partner : {Partner::wall, Partner::particle}) {
            for (auto scheme : {kGear, kVerlet}) {
                const auto r = run_paper_test({1, partner, scheme, 100, law, 1.5});
                EXPECT_NEAR(r.rebound_speed / Table1::speed, 1.0, 1e-3) << describe({1, partner, scheme, 100, law});
            }
            const auto coarse = run_paper_test({1, partner, kTaylor, 100, law, 1.5});
            const auto fine = run_paper_test({1, partner, kTaylor, 1000, law, 1.5});
            EXPECT_NEAR(fine.rebound_speed / Table1::speed, 1.0, 1e-2);
            EXPECT_LT(std::abs(fine.rebound_speed - 1.0), std::abs(coarse.rebound_speed - 1.0));
        }
}

// Test 2: the linear spring-dashpot's coefficient of restitution, e = exp(-gamma pi / (2 w_d)),
// w_d = sqrt(w0^2 - gamma^2/4), computed here from Table 1's data independently of the
// engine. The damping force jumps by gamma m_ij v at separation, which the schemes see up to one
// step late, so the rebound speed is known to gamma dt v: that is the tolerance.
TEST(Restitution, DampedLinearContactMatchesAnalyticCoefficient) {
    const double e_star = Table1::youngs_modulus / (2 * (1 - Table1::poisson_ratio * Table1::poisson_ratio));
    const double k = 4.0 / 3.0 * e_star * Table1::radius;  // wall case: R_ij = R, m_ij = m
    const double w0 = std::sqrt(k / Table1::mass), g = Table1::gamma_n;
    const double wd = std::sqrt(w0 * w0 - 0.25 * g * g);
    const double e = std::exp(-g * M_PI / (2 * wd));
    for (auto partner : {Partner::wall, Partner::particle})
        for (auto scheme : {kGear, kVerlet}) {
            const auto r = run_paper_test({2, partner, scheme, 1000, NormalModel::hooke, 1.5});
            EXPECT_NEAR(r.rebound_speed_exact, e * Table1::speed, 1e-9);
            EXPECT_NEAR(r.rebound_speed / Table1::speed, e, g * r.dt * e) << describe({2, partner, scheme, 1000});
            EXPECT_NEAR(r.contact_duration, M_PI / wd, r.dt);
        }
}

// Hertz law (Test 1 with alpha = 3/2): contact duration and maximum overlap of Hertz theory,
// h_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5), T_c = 2.9432 h_max / v. At T_c/100 Gear and
// Verlet are within 1e-3 of both (measured 5e-5 or better); Taylor within 1e-2 at T_c/1000.
TEST(HertzTheory, ContactDurationAndMaximumOverlap) {
    const double e_star = Table1::youngs_modulus / (2 * (1 - Table1::poisson_ratio * Table1::poisson_ratio));
    for (auto partner : {Partner::wall, Partner::particle}) {
        const double share = partner == Partner::wall ? 1.0 : 0.5;
        const double r = share * Table1::radius, m = share * Table1::mass, v = Table1::speed;
        const double h_max = std::pow(15 * m * v * v / (16 * e_star * std::sqrt(r)), 0.4);
        const double t_c = 2.9432 * h_max / v;
        for (auto [scheme, n, tol] : {std::tuple{kGear, 100.0, 1e-3}, {kVerlet, 100.0, 1e-3}, {kTaylor, 1000.0, 1e-2}}) {
            const auto res = run_paper_test({1, partner, scheme, n, NormalModel::hertz, 1.5});
            SCOPED_TRACE(describe({1, partner, scheme, n, NormalModel::hertz}));
            EXPECT_NEAR(res.contact_duration / t_c, 1.0, tol);
            // overlap: the moving particle's share of it is what z records; compare the overlap itself
            EXPECT_NEAR(res.max_overlap / h_max, 1.0, tol);
        }
    }
}

// The second reading of Table 2 (validation/released_reading.hpp). Its reference first: the
// undamped Hertz impact keeps its speed (e = 1) and lasts the closed-form T_c = 2.868 (m_ij^2 /
// (k^2 v0))^(1/5) (k = 4/3 E* sqrt(R_ij)), which table1_collision_time gives.
TEST(ReleasedReading, ReferenceIsTheHertzImpact) {
    const ReleasedReference elastic(1);
    EXPECT_NEAR(elastic.rebound_speed(), Table1::speed, 1e-9);
    const double tc = table1_collision_time(NormalModel::hertz, Partner::particle);
    EXPECT_NEAR((elastic.contact_end() - elastic.contact_start()) / tc, 1.0, 1e-6);
    EXPECT_NEAR(elastic.contact_start(), kReleaseGap / Table1::speed, 1e-15);
    const ReleasedReference damped(2);
    EXPECT_LT(damped.rebound_speed(), 0.95 * Table1::speed);
}

// Test 1 under this reading against Table 2 as printed: within 30 % for every scheme at both
// steps (measured: Gear 22.2 and 1.81 um against 18 and 2, Verlet 162 and 19.0 against 179 and
// 21, Taylor 6370 and 1850 against 6101 and 2079; the paper's 2 um is rounded to one digit, so
// 25 % is its own uncertainty there). Tests 2 and 3 are not reproduced by this reading (nor by
// any tried; docs/validation.md): not asserted.
TEST(ReleasedReading, Test1MatchesTable2WithinThirtyPercent) {
    const double paper[3][2] = {{0.000018, 0.000002}, {0.000179, 0.000021}, {0.006101, 0.002079}};
    const IntegratorKind schemes[3] = {kGear, kVerlet, kTaylor};
    for (int s = 0; s < 3; ++s)
        for (int k = 0; k < 2; ++k) {
            const double n = k == 0 ? 10 : 30;
            const double error = run_released_test(1, schemes[s], n).error;
            EXPECT_NEAR(error / paper[s][k], 1.0, 0.3) << to_string(schemes[s]) << " at T_c/" << n;
        }
}
