// microstructure.hpp: histograms of the microstructure observables (physics.md 11), summed
// over the frames sampled in the averaging window, and the latest layer-order value.
// Counts are integers, so the sums do not depend on the order of accumulation.
#pragma once

#include <cstdint>
#include <vector>

namespace components {

struct Microstructure {
    // Settings (physics.md 11 defaults).
    double bin = 0.05;          // side of the square g(r1, r2) bins (a)
    double range = 6.0;         // |r1|, |r2| <= range (a)
    double slice = 0.1;         // |r . d3| < slice (a)
    int angle_bins = 72;        // g_c(theta) bins over (-pi, pi]
    double contact_factor = 1.01;  // near contact: r < contact_factor (a_i + a_j)

    // Accumulated over frames: ordered pairs per bin, row-major with r2 as the row.
    std::vector<std::uint64_t> lab, principal;   // (e_x, e_y) and (d1, d2) frames
    std::vector<std::uint64_t> angles;           // near-contact pair directions, each pair twice
    std::uint64_t frames = 0;
    double density_sum = 0;     // sum over frames of N n = N^2 / V (for the normalisation)
    double particles_sum = 0;   // sum over frames of N

    double order = 0;           // layer order of the latest observed state (0 random, 1 layered)

    int bins_per_axis() const { return static_cast<int>(2.0 * range / bin + 0.5); }
};

}  // namespace components
