#include "demmat/core/vec3.hpp"

#include "demmat/core/vector_clones.hpp"

namespace demmat {

// x - x is 0 for a finite x and NaN for an infinite or NaN one. The flags are doubles (GCC 12
// vectorises no loop that mixes double and int lanes), and there are eight of them, kept apart:
// one flag is a chain of selects through every component, whose latency (one select per vector
// per three cycles) made this scan 6 % of a 600-particle keel step; eight independent lanes
// fill the vector units instead. No early exit: the common case is all finite.
DEMMAT_VECTOR_CLONES
bool all_finite(const double* __restrict c, std::size_t begin, std::size_t end) {
    constexpr std::size_t lanes = 8;
    double bad[lanes] = {};
    std::size_t k = begin;
    for (; k + lanes <= end; k += lanes)
        for (std::size_t l = 0; l < lanes; ++l) bad[l] = c[k + l] - c[k + l] != 0.0 ? 1.0 : bad[l];
    for (; k < end; ++k) bad[0] = c[k] - c[k] != 0.0 ? 1.0 : bad[0];
    double any = 0;
    for (double b : bad) any = b != 0.0 ? 1.0 : any;
    return any == 0;
}

}  // namespace demmat
