#pragma once
// Particles poured into a region during a stage, at a rate (count or mass per second), as
// LIGGGHTS's `fix insert/rate/region` does: before each step the inserter places what is due by
// the end of that step at random positions in the region, clear of every particle there and of
// every wall, each new particle with the next free global id (World::insert_particles).
//
// What is due is a function of the stage's step count alone (floor(rate (n + 1) dt) particles,
// or as many as keep the inserted mass at or below rate (n + 1) dt), never a sum of increments,
// so it is exact and a restart computes it the same. A particle gets `attempts` random positions;
// when none is free, the step stops trying (the region is full), and what is due carries over to
// the next steps as the shortfall: never an endless loop, and at most `attempts` failed tries per
// step. The next radius is drawn once and kept until it is placed, so a full region does not
// favour small particles, and the mass rate counts the particle that will actually go in.
//
// Random numbers come from core/random.hpp's Rng (std::mt19937_64, whose sequence the standard
// fixes), seeded from the entry's seed, the stage and the entry; radii are drawn by the same
// RadiusDistribution as the scenario's generators. The generator's state, the counts and the
// pending radius are the checkpoint state (save_state / load_state): a resumed pour is bitwise
// the same.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "demmat/core/binary_io.hpp"
#include "demmat/core/random.hpp"
#include "demmat/core/vec3.hpp"

namespace demmat {

class World;

struct InsertSpec {
    Vec3 region_min, region_max;  // m: every new sphere lies inside this box
    int material = 0;
    double density = 0;           // kg/m^3, the material's (the mass of a new particle)
    RadiusDistribution radius;
    double count_rate = 0;        // particles/s, or 0 ...
    double mass_rate = 0;         // ... kg/s (exactly one of them > 0)
    std::uint64_t max_count = 0;  // 0: no limit (the stage's end stops the pour)
    double max_mass = 0;          // kg; 0: no limit
    Vec3 velocity;                // m/s, of every new particle ...
    double velocity_jitter = 0;   // ... plus components uniform in [-jitter, jitter]
    std::uint64_t seed = 1;
    std::uint64_t attempts = 100;  // random positions tried per particle before the step gives up
};

class Inserter {
public:
    // stage, entry: where the spec sits in the scenario, mixed into the seed so that two entries
    // with the same seed pour differently.
    Inserter(const InsertSpec& spec, std::uint64_t stage, std::uint64_t entry);

    // Before step `stage_step` (0 for the stage's first) of the world's current time step:
    // places what is due by the end of that step.
    void before_step(World& world, std::uint64_t stage_step);

    std::uint64_t inserted() const { return inserted_; }
    double inserted_mass() const { return inserted_mass_; }
    // Particles due that found no free place yet (mass rate: the mass due but not inserted, in
    // particles of the next one's mass, rounded down, at least 1 while any is due).
    std::uint64_t shortfall() const { return shortfall_; }
    bool finished() const;  // the total count or mass is reached

    void save_state(BinaryWriter& out) const;
    void load_state(BinaryReader& in);

private:
    double mass_of(double r) const;

    InsertSpec spec_;
    Rng rng_;
    std::uint64_t inserted_ = 0;
    double inserted_mass_ = 0;
    double pending_radius_ = 0;  // drawn, not placed yet; 0: none
    std::uint64_t shortfall_ = 0;
};

}  // namespace demmat
