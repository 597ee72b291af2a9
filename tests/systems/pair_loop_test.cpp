// The pair loop: every pair visited once, and reductions whose bits do not depend on the
// number of threads (against a serial loop where the reduction is exact).
#include "systems/shared/pair_loop.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace {

constexpr std::size_t n = 100003;   // not a multiple of any grain or chunk

double value(std::size_t p) { return std::sin(0.37 * static_cast<double>(p)) * 1e3 / (1.0 + static_cast<double>(p % 97)); }

struct Results {
    std::vector<int> visits;
    double max = 0, sum = 0;
    std::size_t count = 0;
};

Results run_on(int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    Results r;
    r.visits.assign(n, 0);
    systems::for_each_pair(n, [&](std::size_t p) { ++r.visits[p]; });
    r.max = systems::max_over_pairs(n, [](std::size_t p) { return std::abs(value(p)); });
    r.count = systems::count_pairs(n, [](std::size_t p) { return value(p) > 0; });
    r.sum = systems::sum_over_pairs(n, 0.0, [](std::size_t p, double& acc) { acc += value(p); });
    return r;
}

std::uint64_t bits(double x)
{
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
}

TEST(PairLoop, VisitsEveryPairOnceAndReducesAlikeOnOneAndTwoThreads)
{
    const Results one = run_on(1), two = run_on(2);
    for (std::size_t p = 0; p < n; ++p) {
        ASSERT_EQ(one.visits[p], 1) << p;
        ASSERT_EQ(two.visits[p], 1) << p;
    }
    double max = 0, sum = 0;
    std::size_t count = 0;
    for (std::size_t p = 0; p < n; ++p) {
        max = std::max(max, std::abs(value(p)));
        count += value(p) > 0;
        sum += value(p);
    }
    EXPECT_EQ(bits(one.max), bits(max));
    EXPECT_EQ(bits(two.max), bits(max));
    EXPECT_EQ(one.count, count);
    EXPECT_EQ(two.count, count);
    EXPECT_EQ(bits(one.sum), bits(two.sum));   // fixed chunks: the same rounding
    EXPECT_NEAR(one.sum, sum, 1e-9 * n * 1e3);
}

TEST(PairLoop, AnEmptyListGivesTheIdentities)
{
    int calls = 0;
    systems::for_each_pair(0, [&](std::size_t) { ++calls; });
    EXPECT_EQ(calls, 0);
    EXPECT_EQ(systems::max_over_pairs(0, [](std::size_t) { return 1.0; }), 0.0);
    EXPECT_EQ(systems::count_pairs(0, [](std::size_t) { return true; }), 0u);
    EXPECT_EQ(systems::sum_over_pairs(0, 0.0, [](std::size_t, double& acc) { acc += 1; }), 0.0);
}

}  // namespace
