// rolling_update.hpp: the rolling and twisting springs' life cycle (physics.md 5.8), after each
// stage's pair update: carry the springs onto a rebuilt list by key (i, j), advance them with
// the stage's relative angular velocity (the predictor's at the step's start normal, the
// corrector's averaged over the step's two solves), project the rolling one on the new tangent
// plane and hold each at its limit, mu_r f_n and mu_w f_n.  New contacts start at zero.
// Built only in a scene with rolling or twisting resistance.
#pragma once

#include "engine/model/laws.hpp"
#include "engine/runtime/access.hpp"
#include "components/world.hpp"
#include "systems/shared/pair_stage.hpp"

#include <string_view>

namespace systems {

struct RollingUpdate {
    static constexpr std::string_view name = "rolling_update";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::velocity, F::integrator_state,
                 F::flow, F::neighbour_state},
                {F::rolling_state}};
    }
    PairStage stage = PairStage::refresh;
    model::ContactLaw law;

    void operator()(components::World& world) const;
};

}  // namespace systems
