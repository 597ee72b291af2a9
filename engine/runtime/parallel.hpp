// parallel.hpp: small parallel helpers whose results do not depend on the thread count.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstddef>
#include <vector>

namespace runtime {

// Sum of f(k) for k in [0, n): partial sums over fixed chunks, combined in chunk order, so
// the rounding is the same whatever the number of threads.  T must support += and T{zero}.
template <class T, class F>
T deterministic_sum(std::size_t n, const T& zero, F&& f, std::size_t chunk = 512)
{
    const std::size_t chunks = (n + chunk - 1) / chunk;
    std::vector<T> partial(chunks, zero);
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
        T local = zero;
        const std::size_t end = std::min(n, (c + 1) * chunk);
        for (std::size_t k = c * chunk; k < end; ++k) f(k, local);
        partial[c] = local;
    });
    T total = zero;
    for (const T& p : partial) total += p;
    return total;
}

}  // namespace runtime
