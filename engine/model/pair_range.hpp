// pair_range.hpp: the tracking range of a pair (physics.md 4.2), shared by neighbour search
// and the pair update so both agree on which pairs interact.
#pragma once

#include <algorithm>

namespace model {

// r_c = (2 + h_max) abar for size ratios in (1/2, 2), else a_i + a_j + h_max min(a_i, a_j).
inline double tracking_range(double ai, double aj, double h_max)
{
    const double beta = aj / ai;
    if (beta > 0.5 && beta < 2.0) return (2.0 + h_max) * 0.5 * (ai + aj);
    return ai + aj + h_max * std::min(ai, aj);
}

}  // namespace model
