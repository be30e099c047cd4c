// The energy budget (output.energy_budget; docs/models.md "Energy budget"): kinetic +
// rotational + gravitational + the springs' energies + what the contacts dissipated - what the
// walls did - what the springs gained from their stiffness changing stays constant, to within
// the integrator's own error, which falls as dt does:
//  - an elastic, frictionless box (Hertz, no damping): nothing is dissipated, the sum is the
//    energy; its drift falls at velocity Verlet's second order (x 4 for dt / 2) and Gear's
//    higher one;
//  - a damped, frictional box (dashpots, Coulomb sliding, Mindlin's k_t, EPSD rolling
//    resistance) on a floor that rises into it (wall work): the dissipated terms account for
//    the energy lost to within a small fraction of it, and the remainder falls as dt does, at
//    first order: with forces that depend on the velocity, velocity Verlet evaluates them at
//    the predicted v + dt a, so the trajectory's dissipation and the measured rates (one per
//    step, at the force time) agree to O(dt). Measured on this box: 1.8 %, 0.84 % and 0.37 % of
//    the dissipated energy at dt = 4, 2 and 1 us.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "demmat/io/scenario.hpp"
#include "demmat/sim/world.hpp"

using namespace demmat;

namespace {

std::string box(const std::string& contact, const std::string& material, const std::string& floor_motion) {
    return R"(
[simulation]
integrator = "verlet"
dt = 1e-5
gravity = [0.0, 0.0, -9.81]
skin = 0.0002
duration = 1.0
[contact]
)" + contact + R"(
[materials.glass]
E = 1e7
nu = 0.3
density = 2500.0
)" + material + R"(
[[particles]]
kind = "lattice"
material = "glass"
region = { min = [0.0, 0.0, 0.0], max = [0.016, 0.016, 0.016] }
radius = { distribution = "uniform", min = 0.0009, max = 0.001 }
spacing = 0.002
velocity_jitter = 0.3
[[walls]]
name = "floor"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "glass"
)" + floor_motion + R"(
[[walls]]
name = "side"
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "glass"
[output]
energy_budget = true
)";
}

struct Drift {
    double worst;       // largest |balance(t) - balance(0)| over the run, J
    double dissipated;  // at the end, J
    double wall_work;
    double kinetic0;    // kinetic + rotational energy at the start, J
};

Drift drift(const std::string& scenario, const std::string& integrator, double dt, double duration) {
    auto s = io::parse_scenario(scenario, "box.toml",
                                {"simulation.integrator=" + integrator, "simulation.dt=" + std::to_string(dt)});
    auto w = io::build_world(s);
    const EnergyReport e0 = w->energies();
    const double start = w->energy_balance();
    Drift d{0, 0, 0, e0.kinetic + e0.rotational};
    const auto steps = static_cast<std::uint64_t>(std::llround(duration / dt));
    const std::uint64_t every = steps / 200;
    for (std::uint64_t k = 1; k <= steps; ++k) {
        w->step();
        if (k % every == 0) d.worst = std::max(d.worst, std::abs(w->energy_balance() - start));
    }
    d.dissipated = w->energy_budget().dissipated();
    d.wall_work = w->energy_budget().wall_work;
    return d;
}

}  // namespace

TEST(EnergyBudget, ElasticBoxConservesItsEnergyAtTheIntegratorsOrder) {
    const std::string s = box("tangential = \"none\"", "gamma_n = 0.0", "");
    for (const char* integrator : {"verlet", "gear5"}) {
        const Drift coarse = drift(s, integrator, 4e-6, 0.004), fine = drift(s, integrator, 2e-6, 0.004);
        EXPECT_EQ(coarse.dissipated, 0.0);
        // the jittered lattice collides throughout: a drift of 1e-4 of the kinetic energy at most
        EXPECT_LT(coarse.worst, 1e-4 * coarse.kinetic0) << integrator;
        // second order for Verlet (x 4 for dt / 2, 3 allowed for the noise of the maximum)
        EXPECT_GT(coarse.worst / fine.worst, 3.0) << integrator << ": " << coarse.worst << " " << fine.worst;
    }
}

TEST(EnergyBudget, DissipationAndWallWorkAccountForTheEnergyLost) {
    const std::string s = box("rolling = \"epsd\"",
                              "gamma_n = 200.0\ngamma_t = 100.0\nmu = 0.4\nmu_r = 0.1\nrolling_damping = 0.3",
                              "motion = { velocity = [0.0, 0.0, 0.05] }");
    const Drift coarse = drift(s, "verlet", 2e-6, 0.01), fine = drift(s, "verlet", 1e-6, 0.01);
    EXPECT_GT(coarse.dissipated, 0.3 * coarse.kinetic0) << "too little dissipated for the test to say anything";
    EXPECT_GT(coarse.wall_work, 0.1 * coarse.dissipated) << "the floor did too little work to be tested";
    EXPECT_LT(fine.worst, 0.005 * fine.dissipated);
    // first order: x 2 for dt / 2 (1.6 allowed for the noise of the maximum)
    EXPECT_GT(coarse.worst / fine.worst, 1.6) << coarse.worst << " " << fine.worst;
}
