#pragma once
// What a scenario's world will do before it runs: the time step against the collision time of
// the stiffest pair (section 3.4: the paper's dt <= T_c/30), the refusals and warnings that
// follow, the steps and memory to expect, and the report `demmat check` prints. One owner of
// these rules for every front end: the command line, Python and a C++ driver.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "demmat/io/scenario.hpp"
#include "demmat/sim/time_step.hpp"
#include "demmat/sim/world.hpp"

namespace demmat::run {

struct RunAssessment {
    TimeStepAdvice advice;
    double dt = 0;                      // s, the run's (resolved from dt_fraction where given)
    std::uint64_t estimated_steps = 0;  // over every stage, each at its full duration
    double total_mass = 0;              // kg, over every rank
    std::size_t memory_bytes = 0;       // an estimate from the particle count
    std::vector<std::string> warnings;  // dt above T_c/30 in a stage, EPSD at a coarse step
    std::vector<std::string> refusals;  // dt above T_c/5 in a stage: a collision is not resolved
};

// Sets the run's dt from simulation.dt_fraction (dt = T_c / dt_fraction of the stiffest pair at
// the impact speed) where the scenario gives one, in both the scenario and the world.
// Collective in a distributed world.
void resolve_time_step(World& world, io::Scenario& scenario);

// The world a scenario describes, ready to run on `threads` threads (0: one): built, its dt
// resolved (resolve_time_step), and, unless `decompose` is false (a caller that assesses the
// bed first), decomposed over the ranks, so that a layer or period too thin for the ghost
// reach throws here. What `demmat run`, Python's build_world and a C++ driver start from.
// Collective when the scenario's comm is distributed.
std::unique_ptr<World> prepare_world(io::Scenario& scenario, int threads, bool decompose = true);

// Checks every stage's dt against T_c at its stiffness (a capped stage against the capped
// material). Collective in a distributed world.
RunAssessment assess(World& world, const io::Scenario& scenario);

// Damping derived from a restitution coefficient e, per material pair (docs/models.md
// "Restitution input"); empty where the run reads gamma_n. gamma_n depends on a contact's
// particles, so it is given for two spheres of the run's smallest and of its largest radius
// (a sphere and the wall where one material has no density).
struct PairDamping {
    std::string pair, rule;
    double e = 0, alpha = 0;
    double gamma_small = -1, gamma_large = -1;  // 1/s; < 0 where it is not a constant (tsuji)
};
std::vector<PairDamping> pair_damping(const World& world);

// The report of `demmat check`: particles, materials, per-pair laws, the time step, the stages,
// the estimated cost (lines ending in '\n'; without the warnings and refusals).
std::string check_report(const World& world, const io::Scenario& scenario, const RunAssessment& assessment);

}  // namespace demmat::run
