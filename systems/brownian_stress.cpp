#include "systems/brownian_stress.hpp"

#include "systems/shared/column_stresslet.hpp"

namespace systems {

void BrownianStress::operator()(components::World& world) const
{
    auto& st = world.stress;
    if (world.stress_request.head && st.has_brownian && world.linear.solution.cols() == 4) {
        const double kt = 1.0 / world.control.rate;   // kT / (F_H a)
        const double n = static_cast<double>(world.particles.size());
        st.brownian = (column_stresslet(world, 3) - st.brownian_start) / (2.0 * volume) -
                      n * kt / volume * Eigen::Matrix3d::Identity();
    }
    world.brownian.drawn = false;
}

}  // namespace systems
