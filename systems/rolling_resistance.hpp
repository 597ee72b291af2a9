// rolling_resistance.hpp: the torques of the rolling and twisting springs (physics.md 5.8):
// T_i = l (n x kr abar psi + kw abar phi n), T_j = -T_i, no force, so no stress of their own.  With
// implicit springs (physics.md 8.5) also each contact's stiffnesses and K (V_aff - V_ref) on the
// rotations: V_ref = 0 for the forces that start a step, the predictor's velocities for the
// corrector's (`corrector`).  Built only in a scene with rolling or twisting resistance.
#pragma once

#include "engine/model/laws.hpp"
#include "engine/runtime/access.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct RollingResistance {
    static constexpr std::string_view name = "rolling_resistance";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::integrator_state, F::rolling_state},
                {F::rolling_load}};
    }
    model::ContactLaw law;
    bool implicit_springs = false;
    bool corrector = false;
    void operator()(components::World& world) const;
};

}  // namespace systems
