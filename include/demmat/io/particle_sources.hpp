#pragma once
// Ways to create particles for a scenario: a lattice filling a region, random insertion
// without overlap, and a CSV file. Random numbers come from std::mt19937_64 (its sequence is
// fixed by the C++ standard) turned into uniforms and normals here rather than by the
// standard distributions, whose algorithms differ between library implementations: the same
// seed gives the same bed on any platform.
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "demmat/core/random.hpp"
#include "demmat/core/vec3.hpp"
#include "demmat/particles/particles.hpp"

namespace demmat::io {

// Bounds on what the generators of one scenario may create, so that no input can exhaust
// memory or keep the parser busy for hours: a scenario asking for more gets an error. The
// defaults suit real runs (20 million particles are about 2 GB of definitions); the fuzzer
// sets small ones, since it explores the parser's logic, not the generators' throughput.
struct GenerationLimits {
    std::size_t max_particles = 20'000'000;        // all generator entries together
    std::size_t max_insertion_tries = 50'000'000;  // per random-insertion entry
};
inline constexpr std::size_t kMaxGeneratedParticles = GenerationLimits{}.max_particles;


// Receives the definitions a generator makes, one at a time and in order, so that a caller
// can keep part of a bed it never holds whole (a distributed run keeps its rank's share).
using ParticleSink = std::function<void(const ParticleDef&)>;

// Centres on a cubic lattice of the given spacing (>= twice the largest radius), centred in
// the region so that every sphere lies inside it; max_count particles (0: every site; a count
// beyond the sites, or more than `limit` sites, throws std::runtime_error),
// filled layer by layer from the low end of the `up` axis (0, 1, 2 = x, y, z).
// Each particle gets a random velocity of components uniform in [-jitter, jitter]. Returns how
// many it gave to `emit`.
std::size_t lattice_fill(const Vec3& lo, const Vec3& hi, const RadiusDistribution& radius, double spacing,
                         int material, Rng& rng, std::size_t max_count, double jitter, int up_axis,
                         const ParticleSink& emit, std::size_t limit = kMaxGeneratedParticles);

// count spheres at random positions inside the region, none overlapping another; throws
// std::runtime_error when attempts * count tries (at most limits.max_insertion_tries) do not
// place them all, or at once when they cannot fit or count exceeds limits.max_particles.
std::vector<ParticleDef> random_fill(const Vec3& lo, const Vec3& hi, std::size_t count,
                                     const RadiusDistribution& radius, int material, Rng& rng, std::size_t attempts,
                                     const GenerationLimits& limits = {});

// CSV with a header naming at least x, y, z, radius (m); optional vx, vy, vz (m/s),
// wx, wy, wz (rad/s), id; each row given to `emit` as it is read (the file is never held
// whole). Returns the count. Throws std::runtime_error naming the file and line.
std::size_t read_particle_csv(const std::string& path, int material, const ParticleSink& emit);

}  // namespace demmat::io
