// particles.hpp: per-particle state as struct-of-arrays (one 3xN matrix or vector per field).
// Lengths in units of the reference radius a; velocities in a * gamma_dot_ref (physics.md 1).
// Particle i is particle i for the whole run; nothing reorders these arrays.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace components {

struct Particles {
    Eigen::Matrix3Xd position;        // centres, lab frame (wrapped at the end of each step)
    Eigen::VectorXd radius;           // a_i / a
    std::vector<std::uint8_t> species;  // 0: small (reference), 1: large
    Eigen::Matrix3Xd velocity_na;     // non-affine translational velocity Delta U (last solve)
    Eigen::Matrix3Xd omega_na;        // non-affine angular velocity Delta Omega (last solve)

    std::size_t size() const { return static_cast<std::size_t>(radius.size()); }

    void resize(std::size_t n)
    {
        const auto m = static_cast<Eigen::Index>(n);
        position.setZero(3, m);
        radius.setOnes(m);
        species.assign(n, 0);
        velocity_na.setZero(3, m);
        omega_na.setZero(3, m);
    }
};

}  // namespace components
