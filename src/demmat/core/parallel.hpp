#pragma once
// Threading policy shared by every loop over particles.
#include <cstddef>

namespace demmat {

// Below this many particles a loop runs on one thread: the fork and barrier of a parallel
// region cost more than the loop.
inline constexpr std::size_t kParallelMinimum = 4096;

}  // namespace demmat
