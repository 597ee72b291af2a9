// rate_control.hpp: stress control (physics.md 8.7).  In the units of the current rate r only the
// repulsion depends on it (amplitude 1/r), so after a split solve the state's dissipative stress at
// any rate r' is, in F_R(0)/a^2,
//     eps_dot kappa (r') = r' A + r B,   A = (sigma - sigma_free) : D_hat / 2,  B = sigma_free : D_hat / 2,
// with sigma_free the repulsive part and the dashpots' response to the repulsion-driven velocity
// (Stress::rate_free).  The system takes r' = (target - r B) / A and scales what the repulsion
// drove by r / r': its velocity column, the total velocities, and the stress parts.  The pair
// forces keep the amplitude 1/r until the next pair update recomputes them with 1/r'.
// Reads the split solution and the stress of this solve; writes the rate, velocities, solution, stress.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct RateControl {
    static constexpr std::string_view name = "rate_control";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::flow}, {F::rate, F::stress, F::linear_system, F::velocity}};
    }
    int stage = 0;   // the solve's stage (0: step start and outputs, 1: corrector), for its warm start
    components::Stress components::World::*stress = &components::World::stress;   // where Stress put this solve's
    void operator()(components::World& world) const;
};

// The rate at which the state of `stress` (computed at `rate`) carries eps_dot kappa = `target`;
// not floored.
double rate_for_stress(const components::Stress& stress, const components::Flow& flow, double rate, double target);

}  // namespace systems
