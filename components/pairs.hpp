// pairs.hpp: interacting pairs ("bonds") as struct-of-arrays, rebuilt by neighbour search.
// Each entry has i < j; r points from i to the image of j (physics.md 0).  Contact history
// (spring xi, contact and sliding flags) is carried across rebuilds by the key (i, j):
// the interaction range is below half the cell, so a pair has one image in range.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace components {

struct Pairs {
    // Identity (set at rebuild).
    std::vector<std::int32_t> i, j;

    // Geometry (updated every pair update).
    Eigen::Matrix3Xd r;           // minimum-image separation x_j + s - x_i (a)
    Eigen::Matrix3Xd shift;       // lattice vector s of the image of j (a)
    Eigen::Matrix3Xd normal;      // r / |r|
    std::vector<double> distance;  // |r| (a)
    std::vector<double> gap;       // reduced gap h = r / abar - 2

    // State.
    std::vector<std::uint8_t> tracked;   // r < r_c: carries repulsion, lubrication or contact
    std::vector<std::uint8_t> contact;   // h <= 0 (section 5.1)
    std::vector<std::uint8_t> sliding;   // Coulomb limit reached in the last pair update
    Eigen::Matrix3Xd xi;                 // tangential spring displacement (a)
    double max_slip_speed = 0;           // largest contact slip speed of the last spring update

    std::size_t size() const { return i.size(); }

    void resize(std::size_t n)
    {
        const auto m = static_cast<Eigen::Index>(n);
        i.resize(n);
        j.resize(n);
        r.setZero(3, m);
        shift.setZero(3, m);
        normal.setZero(3, m);
        distance.assign(n, 0.0);
        gap.assign(n, 0.0);
        tracked.assign(n, 0);
        contact.assign(n, 0);
        sliding.assign(n, 0);
        xi.setZero(3, m);
    }
};

}  // namespace components

namespace components {

// For each particle, the pairs it belongs to in ascending pair order (CSR), so per-particle
// sums over pairs are gathered in a fixed order whatever the thread count.
struct ParticlePairs {
    std::vector<std::int32_t> start;   // size N + 1
    std::vector<std::int32_t> pair;    // pair indices
    std::vector<std::uint8_t> second;  // 1 when the particle is the pair's j
};

}  // namespace components
