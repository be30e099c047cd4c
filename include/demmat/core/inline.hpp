#pragma once
// Forced inlining for the force loop's inner calls (the geometry and the law's slots): GCC
// stops inlining them into the loop at -O3 once the law has a few slots, and a call per
// contact, returning its results through memory, costs 10-30 % of the loop (perf, measured in
// docs/performance.md).
#define DEMMAT_ALWAYS_INLINE [[gnu::always_inline]] inline
