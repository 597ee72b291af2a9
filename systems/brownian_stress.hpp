// brownian_stress.hpp: the thermal stress of the step's start state (physics.md 16), completed
// after the corrector's solve.  The step's thermal force F_B drives the stresslet S0 = A(X) F_B at
// the start and S1 = A(X') F_B at the predicted state X' = X + dt U, where A maps a force to the
// stresslet of the velocity it drives; (S1 - S0) / 2 averages to -kT div(R_SU R_FU^-1), the
// Brownian stresslet, because the displacement dt R_FU^-1 F_B is correlated with F_B.  S0 has
// zero mean: it is there to cancel most of S1's variance.  With the particles' kinetic part
// -n kT I the thermal stress is complete.  Then the step's force is spent (Brownian::drawn).
// A state evaluated without a step gets the kinetic part alone.
// Reads what the stresslet of a solution column needs and the stress request; writes the stress
// and the Brownian state.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct BrownianStress {
    static constexpr std::string_view name = "brownian_stress";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::resistance, F::linear_system, F::radius, F::rate,
                 F::stress_request},
                {F::stress, F::brownian}};
    }
    double volume = 1;   // cell volume (a^3)
    // A state evaluated without a step (a run's first row, a stage's or the run's last) has no
    // thermal force, so no stresslet to complete: only the kinetic part.
    bool without_step = false;
    void operator()(components::World& world) const;
};

}  // namespace systems
