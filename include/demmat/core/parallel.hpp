#pragma once
// Threading policy shared by every loop over particles.
#include <cstddef>

namespace demmat {

// Below this particle count a step runs on one thread, whatever the thread count asked for; at
// or above it every loop over particles runs on all threads (the force pass, the list builds,
// the integrators, clearing, body forces, the scans).
//
// One count for all loops, because each thread should keep touching the same particles: with
// the light loops (Verlet's updates, clearing: ~1-5 ns a particle) left on one thread below
// 4096 particles, as an earlier build did, the force pass's second thread had to fetch the
// positions and velocities of its block from the first core's cache every step, and the first
// fetched them back for the integrator. Making every loop parallel from 256 particles was
// 13-25 % faster on two threads at 1,000-4,000 particles (dense crops of the 10^4 bench bed).
// Below about 1,000 particles two threads gain nothing even so: a parallel region costs about
// 4 us on the 2-core VM we measure on, and a step of 600 particles (the paper's keel slab)
// takes about 50 us: 0.084 us per particle-step on one thread against 0.107 on two (a dense
// 590-particle crop); at 1,000 particles the two are even, at 2,000 two threads are 1.3 x faster.
inline constexpr std::size_t kParallelMinimum = 1024;

}  // namespace demmat
