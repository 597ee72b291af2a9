// brownian_force.hpp: the step's thermal force (physics.md 16), with covariance 2 kT R / dt for
// the resistance R of the state at the step's start.  R is drag plus one positive semi-definite
// 12 x 12 block per lubricated pair or contact, so a force of covariance R is the sum of
// independent ones: sqrt(drag) times normal numbers per particle, and per pair its block's factor
// (pivoted LDL^T) times twelve normal numbers.  That is exact for any solver, direct or iterative,
// and needs no factor of the whole matrix.  The numbers come from model::RandomNumbers keyed by the
// step, the particle or the pair's two particles: threads and resumes draw the same ones.
// kT = F_0 a / Pe with F_0 = kT / a: in F_H a it is 1 / rate.
// Reads pairs, resistance blocks, radii, the step and the rate; writes the Brownian force.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct BrownianForce {
    static constexpr std::string_view name = "brownian_force";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::resistance, F::radius, F::integrator_state,
                 F::clock, F::rate},
                {F::brownian}};
    }
    double drag = 1.0;   // c_sd, as in the solve
    void operator()(components::World& world) const;
};

// A vector of covariance A for a symmetric positive semi-definite 12 x 12 A, from twelve
// independent standard normal numbers z.
Eigen::Matrix<double, 12, 1> correlated_force(const Eigen::Matrix<double, 12, 12>& a,
                                              const Eigen::Matrix<double, 12, 1>& z);

}  // namespace systems
