// rolling.hpp: the rolling and twisting springs of the contacts (physics.md 5.8), struct-of-arrays
// over the pairs.  Sized only in a scene with rolling or twisting resistance; empty otherwise.
// The springs belong to the pair list they were advanced on (`key`); after a rebuild the rolling
// update carries them onto the same keys (i, j) of the new list.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace components {

struct Rolling {
    bool enabled = false;                // the scene has rolling or twisting resistance

    // State, per pair (carried across rebuilds, stored in checkpoints).
    Eigen::Matrix3Xd roll;               // rolling displacement psi (a), in the tangent plane
    std::vector<double> twist;           // twisting displacement phi (a)
    std::vector<std::uint8_t> rolling_at_limit, twisting_at_limit;   // held at mu_r F_n, mu_w F_n
    std::vector<std::uint64_t> key;      // (i << 32) | j of the list the springs were advanced on
    std::uint64_t list_rebuilds = 0;     // the neighbour list's rebuild count when they were

    // The springs at the step's start and the contacts after its first stage, taken by that stage.
    Eigen::Matrix3Xd roll_start;
    std::vector<double> twist_start;
    std::vector<std::uint8_t> contact_first;

    // Written by the rolling resistance: per pair the torques (T_i, T_j) of both springs, and
    // with implicit springs the stiffnesses kr abar l^2, kw abar l^2 (0 at the limit) of K and
    // K (V_aff - V_ref) on the rotations (physics.md 8.5).
    Eigen::Matrix<double, 6, Eigen::Dynamic> torque;
    std::vector<double> stiffness_rolling, stiffness_twisting;
    Eigen::Matrix<double, 6, Eigen::Dynamic> stiffness_torque;

    std::size_t size() const { return twist.size(); }

    void resize(std::size_t n)
    {
        const auto m = static_cast<Eigen::Index>(n);
        roll.setZero(3, m);
        twist.assign(n, 0.0);
        rolling_at_limit.assign(n, 0);
        twisting_at_limit.assign(n, 0);
        key.assign(n, 0);
    }
};

}  // namespace components
