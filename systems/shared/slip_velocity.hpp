// slip_velocity.hpp: the slip velocity of j's surface relative to i's at a contact (physics.md
// 5.2), from the relative translational velocity U_j* - U_i and the total angular velocities;
// shared by the pair update (which advances the springs with it) and the stick-slip iteration
// (which finds the springs the pair update will find).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace systems {

inline Eigen::Vector3d slip_velocity(const Eigen::Vector3d& n, const Eigen::Vector3d& du_rel,
                                     const Eigen::Vector3d& omega_i, const Eigen::Vector3d& omega_j, double ai, double aj)
{
    const Eigen::Vector3d v = du_rel - (ai * omega_i + aj * omega_j).cross(n);
    return v - n.dot(v) * n;
}

}  // namespace systems
