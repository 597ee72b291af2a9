// brute_force_overlap.hpp: the deepest surface overlap a_i + a_j - r of a configuration over
// all pairs i < j, minimum image in its orthogonal periodic box, O(N^2): an independent check
// of the cell-list searches.
#pragma once

#include "engine/io/configuration.hpp"

#include <algorithm>
#include <cmath>

namespace test_support {

// `floor` is returned when no pair overlaps deeper (io::max_surface_overlap uses -1).
inline double brute_force_max_overlap(const io::Configuration& c, double floor)
{
    const double box[3] = {c.lx, c.ly, c.lz};
    double worst = floor;
    for (Eigen::Index i = 0; i < c.position.cols(); ++i)
        for (Eigen::Index j = i + 1; j < c.position.cols(); ++j) {
            double r2 = 0;
            for (int d = 0; d < 3; ++d) {
                double dx = c.position(d, j) - c.position(d, i);
                dx -= box[d] * std::round(dx / box[d]);
                r2 += dx * dx;
            }
            worst = std::max(worst, c.radius(i) + c.radius(j) - std::sqrt(r2));
        }
    return worst;
}

}  // namespace test_support
