#pragma once
// What the outputs read of the whole bed, in one pass over the owned particles and one
// reduction over the ranks: the series row, the frame's wall extent, the stage runner's
// kinetic-energy stop and Python's world.observables(). Each sum keeps the order the outputs
// have always printed (slot by slot, one rank's then the ranks' sum), so series.csv keeps its
// bits; only the collectives are fused.
#include <cstdint>

#include "demmat/core/vec3.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat {

class World;

// One rank's share (the pass without the reduction); World::energies adds its own terms to it.
struct MotionSums {
    double kinetic = 0, rotational = 0;  // J: sum of m |v|^2 / 2, of I |omega|^2 / 2
    double mass = 0;                     // kg
    std::uint64_t particles = 0;
    // the spheres' bounding box (centre -+ radius); lo > hi without particles
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
};
MotionSums motion_sums(const ParticleStore& p);

struct Observables {
    double kinetic = 0, rotational = 0;  // J
    double mass = 0;                     // kg, of the particles in the world
    std::uint64_t particles = 0;
    Vec3 lo, hi;  // the bed's bounding box; both zero without particles
    // of the last force evaluation, already summed over the ranks by the step
    std::size_t contacts = 0, sliding = 0;
    double max_overlap_ratio = 0;
};

// Collective when distributed: one allreduce (Comm::sum_and_min) of the four sums and the six
// bounds. Call World::prepare() first where the world may not have stepped yet.
Observables observe(const World& world);

}  // namespace demmat
