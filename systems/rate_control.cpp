#include "systems/rate_control.hpp"

#include "engine/model/units.hpp"
#include "systems/shared/solution_velocities.hpp"

#include <algorithm>

namespace systems {

double rate_for_stress(const components::Stress& stress, const components::Flow& flow, double rate, double target)
{
    const Eigen::Matrix3d d_hat = flow.strain_rate / flow.eps_dot;
    // kappa / eta0 = 6 pi sigma:D_hat, and eps_dot kappa = rate kappa / (12 pi) in F_R(0)/a^2.
    const auto in_fr = [&](const Eigen::Matrix3d& sigma) {
        return model::dissipative_stress(6.0 * model::pi * (sigma.array() * d_hat.array()).sum(), 1.0);
    };
    const double free = rate * in_fr(stress.rate_free());
    const double scaled = in_fr(stress.total() - stress.rate_free());
    return (target - free) / scaled;
}

void RateControl::operator()(components::World& world) const
{
    auto& control = world.control;
    if (!(control.stress_target > 0)) return;
    const double rate = control.rate;
    auto& st = world.*stress;
    double next = rate_for_stress(st, world.flow, rate, control.stress_target);
    if (!(next >= components::rate_floor)) {   // also a state that resists no strain (A <= 0)
        next = components::rate_floor;
        ++control.floored;
    }
    const double f = rate / next;
    auto& lin = world.linear;
    lin.solution.col(2) *= f;
    if (lin.warm_split.cols() == 3) lin.warm_split.col(2) *= f;
    take_solution(world, stage);
    st.repulsive *= f;
    st.contact += (f - 1.0) * st.contact_of_repulsion;
    st.contact_of_repulsion *= f;
    st.rate = next;
    control.rate = next;
}

}  // namespace systems
