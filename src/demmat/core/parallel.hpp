#pragma once
// Threading policy shared by every loop over particles.
#include <cstddef>

namespace demmat {

// Below these particle counts a loop runs on one thread, since forking and joining a parallel
// region (a few microseconds) would cost more than the loop saves. Loops that do little per
// particle (clearing, scanning, Verlet's updates, body forces: ~1-5 ns) go parallel only for
// large systems; the force pass and the pair list build (~100 ns per particle) and Gear's
// predictor-corrector (~20 ns) already pay off for a few hundred particles, such as the
// paper's keel slab.
inline constexpr std::size_t kParallelMinimum = 4096;
inline constexpr std::size_t kParallelMinimumHeavy = 256;

}  // namespace demmat
