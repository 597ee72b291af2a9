#include "systems/brownian_stress.hpp"

#include "systems/shared/column_stresslet.hpp"

namespace systems {

void BrownianStress::operator()(components::World& world) const
{
    auto& st = world.stress;
    const double kt = 1.0 / world.control.rate;   // kT / (F_H a)
    const Eigen::Matrix3d kinetic = -static_cast<double>(world.particles.size()) * kt / volume * Eigen::Matrix3d::Identity();
    if (without_step) {
        if (st.has_brownian) st.brownian = kinetic;
    } else if (world.stress_request.head && st.has_brownian && world.linear.solution.cols() == 4) {
        st.brownian = (column_stresslet(world, 3) - st.brownian_start) / (2.0 * volume) + kinetic;
    }
    world.brownian.drawn = false;
}

}  // namespace systems
