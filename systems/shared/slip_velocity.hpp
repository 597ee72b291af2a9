// slip_velocity.hpp: the slip velocity of j's surface relative to i's at a contact (physics.md
// 5.2), from the relative translational velocity U_j* - U_i and the total angular velocities;
// shared by the pair update (which advances the springs with it) and the stick-slip iteration
// (which finds the springs the pair update will find), with the corrector's averaged form.
#pragma once

#include "components/world.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace systems {

inline Eigen::Vector3d slip_velocity(const Eigen::Vector3d& n, const Eigen::Vector3d& du_rel,
                                     const Eigen::Vector3d& omega_i, const Eigen::Vector3d& omega_j, double ai, double aj)
{
    const Eigen::Vector3d v = du_rel - (ai * omega_i + aj * omega_j).cross(n);
    return v - n.dot(v) * n;
}

// The corrector's slip velocity of pair p (column c): the velocities averaged over the step's
// predictor and corrector, and the image velocity over L s(t) and L s(t + dt), i.e. the relative
// affine velocity L (r(X) + r(X')) / 2, about the current normal.
inline Eigen::Vector3d corrector_slip_velocity(const components::World& world, Eigen::Index c, int i, int j,
                                               double ai, double aj)
{
    const auto& flow = world.flow;
    const auto& start = world.integrator;
    const auto& particles = world.particles;
    const Eigen::Vector3d du = 0.5 * flow.grad_u * (start.pair_r_start.col(c) + world.pairs.r.col(c)) +
                               0.5 * (start.velocity_pred.col(j) + particles.velocity_na.col(j)) -
                               0.5 * (start.velocity_pred.col(i) + particles.velocity_na.col(i));
    const Eigen::Vector3d oi = flow.omega_inf + 0.5 * (start.omega_pred.col(i) + particles.omega_na.col(i));
    const Eigen::Vector3d oj = flow.omega_inf + 0.5 * (start.omega_pred.col(j) + particles.omega_na.col(j));
    return slip_velocity(world.pairs.normal.col(c), du, oi, oj, ai, aj);
}

}  // namespace systems
