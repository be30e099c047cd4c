#pragma once
// Threading policy shared by every loop over particles, and the loops that apply it.
#include <algorithm>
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

// Whether a loop over n particles runs on `threads` threads.
inline bool runs_parallel(int threads, std::size_t n) { return threads > 1 && n >= kParallelMinimum; }

// The loops below run serially without entering the OpenMP runtime at all: a region with a
// false `if` clause still goes through libgomp, whose end of a team wakes a futex, a system
// call even for a team of one (about 1 us on the VM, where system calls are dear; some ten
// regions a step were 8 % of a 600-particle step). Parallel, they split [0, n) into equal
// static blocks, one per thread, so the partition depends only on n and the thread count.

// body(i) for every i in [0, n).
template <class Body>
void for_each_index(int threads, std::size_t n, Body&& body) {
    if (!runs_parallel(threads, n)) {
        for (std::size_t i = 0; i < n; ++i) body(i);
        return;
    }
#pragma omp parallel for num_threads(threads) schedule(static)
    for (std::size_t i = 0; i < n; ++i) body(i);
}

// Where block t of `blocks` equal blocks of [0, n) begins (block t ends where t + 1 begins):
// every threaded loop over particles splits them so, by count alone.
inline std::size_t block_start(std::size_t n, std::size_t t, std::size_t blocks) { return n * t / blocks; }

// How many blocks the loops split n particles into: one per thread, or the one whole range.
inline std::size_t block_count(int threads, std::size_t n) {
    return runs_parallel(threads, n) ? static_cast<std::size_t>(threads) : 1;
}

// fn(block, begin, end) over the block_count(threads, n) equal blocks of [0, n), block t on
// thread t (the whole range serially, as block 0).
template <class Fn>
void for_each_numbered_block(int threads, std::size_t n, Fn&& fn) {
    if (!runs_parallel(threads, n)) {
        fn(std::size_t{0}, std::size_t{0}, n);
        return;
    }
    const auto t_count = static_cast<std::size_t>(threads);
#pragma omp parallel for num_threads(threads) schedule(static, 1)
    for (std::size_t t = 0; t < t_count; ++t) fn(t, block_start(n, t, t_count), block_start(n, t + 1, t_count));
}

// fn(begin, end) over equal blocks of [0, n), one block per thread (the whole range serially).
template <class Fn>
void for_each_block(int threads, std::size_t n, Fn&& fn) {
    for_each_numbered_block(threads, n, [&](std::size_t, std::size_t begin, std::size_t end) { fn(begin, end); });
}

// Whether pred(i) holds for every i in [0, n) (every i is tested: pred must have no effects).
template <class Pred>
bool all_indices(int threads, std::size_t n, Pred&& pred) {
    bool all = true;
    if (!runs_parallel(threads, n)) {
        for (std::size_t i = 0; i < n; ++i) all = all && pred(i);
        return all;
    }
#pragma omp parallel for num_threads(threads) schedule(static) reduction(&& : all)
    for (std::size_t i = 0; i < n; ++i) all = all && pred(i);
    return all;
}

// The largest value(i) over [0, n) (0 if none is larger), and in `all_numbers` whether every
// value was a number: std::max drops a NaN, which the caller usually must not miss.
template <class Value>
double largest_value(int threads, std::size_t n, Value&& value, bool& all_numbers) {
    double top = 0;
    bool numbers = true;
    // no captures: in the parallel loop it must update the threads' own copies
    const auto keep = [](double& largest, bool& finite, double v) {
        largest = std::max(largest, v);
        finite = finite && v == v;
    };
    if (!runs_parallel(threads, n)) {
        for (std::size_t i = 0; i < n; ++i) keep(top, numbers, value(i));
    } else {
#pragma omp parallel for num_threads(threads) schedule(static) reduction(max : top) reduction(&& : numbers)
        for (std::size_t i = 0; i < n; ++i) keep(top, numbers, value(i));
    }
    all_numbers = numbers;
    return top;
}

}  // namespace demmat
