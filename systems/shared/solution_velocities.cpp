#include "systems/shared/solution_velocities.hpp"

namespace systems {

void take_solution(components::World& world, int stage)
{
    auto& lin = world.linear;
    lin.warm_total = lin.solution.rowwise().sum();
    lin.warm_stage[static_cast<std::size_t>(stage)] = lin.warm_total;
    if (world.control.stress_target > 0) {   // (total, repulsion's part): stress control's columns
        auto& warm = lin.warm_stage_rate_free[static_cast<std::size_t>(stage)];
        warm.resize(lin.solution.rows(), 2);
        warm.col(0) = lin.warm_total;
        warm.col(1) = lin.solution.col(2);
    }
    const int d = lin.dofs_per_particle;
    auto& particles = world.particles;
    const auto n = static_cast<Eigen::Index>(particles.size());
    for (Eigen::Index k = 0; k < n; ++k) {
        particles.velocity_na.col(k) = lin.warm_total.segment(k * d, 3);
        particles.omega_na.col(k) = d == 6 ? Eigen::Vector3d(lin.warm_total.segment(k * d + 3, 3)) : Eigen::Vector3d::Zero();
    }
}

}  // namespace systems
