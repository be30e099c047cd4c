// The paper's validation (section 4, Tables 1-2): Tests 1-3, particle-wall and
// particle-particle, for the three integrators, against closed-form solutions (Hooke's law and
// the linear spring-dashpot) and Hertz theory. See docs/validation.md for the readings chosen.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "demmat/sim/time_step.hpp"
#include "demmat/validation/paper_tests.hpp"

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

TEST(ConvergenceOrder, Print) {
    for (int test : {1, 2, 3})
        for (auto partner : {Partner::wall, Partner::particle})
            for (auto scheme : {kGear, kVerlet, kTaylor})
                printf("test %d %s %s order %.3f\n", test, partner == Partner::wall ? "wall" : "particle",
                       to_string(scheme).c_str(), measured_order(test, partner, scheme));
}
