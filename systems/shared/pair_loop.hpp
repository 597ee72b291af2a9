// pair_loop.hpp: the one loop over the pair list that every pair system runs.  A pair system
// writes a pair evaluator, a callable on one pair index p that reads what it needs and writes
// only pair p's entries; the loop owns the parallel split, the reductions and their
// determinism, so the results are the same bits on any number of threads.
#pragma once

#include "engine/runtime/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cstddef>
#include <utility>

namespace systems {

// Pairs per task: a pair's work is 0.1-1 us, so a task is tens of microseconds.
inline constexpr std::size_t pair_grain = 256;

// evaluate(p) for every pair p in [0, n).
template <class Evaluate>
void for_each_pair(std::size_t n, Evaluate&& evaluate)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, pair_grain), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t p = range.begin(); p != range.end(); ++p) evaluate(p);
    });
}

// The largest evaluate(p), at least 0.  The maximum does not depend on the grouping.
template <class Evaluate>
double max_over_pairs(std::size_t n, Evaluate&& evaluate)
{
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, pair_grain), 0.0,
        [&](const tbb::blocked_range<std::size_t>& range, double acc) {
            for (std::size_t p = range.begin(); p != range.end(); ++p) acc = std::max(acc, evaluate(p));
            return acc;
        },
        [](double a, double b) { return std::max(a, b); });
}

// The number of pairs for which evaluate(p) is true.  An integer sum does not depend on the grouping.
template <class Evaluate>
std::size_t count_pairs(std::size_t n, Evaluate&& evaluate)
{
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, pair_grain), std::size_t{0},
        [&](const tbb::blocked_range<std::size_t>& range, std::size_t acc) {
            for (std::size_t p = range.begin(); p != range.end(); ++p) acc += evaluate(p) ? 1 : 0;
            return acc;
        },
        [](std::size_t a, std::size_t b) { return a + b; });
}

// The sum of what evaluate(p, acc) adds to acc, over fixed chunks of pairs combined in chunk
// order (runtime::deterministic_sum), so a floating-point sum rounds alike on any thread count.
template <class T, class Evaluate>
T sum_over_pairs(std::size_t n, const T& zero, Evaluate&& evaluate)
{
    return runtime::deterministic_sum(n, zero, std::forward<Evaluate>(evaluate));
}

}  // namespace systems
