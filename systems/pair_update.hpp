// pair_update.hpp: pair geometry and contact life cycle (physics.md 5.1, 5.2, 8.3 steps 4, 7).
// For each listed pair: advance the tangential spring with the slip velocity of the stage,
// recompute the minimum-image geometry at the current positions, decide tracked/contact,
// project the spring on the new tangent plane and apply the Coulomb or critical-load law
// (whose F_CL / F_H follows the state's rate).
// Reads positions, radii, cell, velocities, integrator state; writes pair geometry and state.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"
#include "engine/model/laws.hpp"
#include "systems/shared/pair_stage.hpp"

#include <string_view>

namespace systems {

struct PairUpdate {
    static constexpr std::string_view name = "pair_update";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::position, F::radius, F::cell, F::velocity, F::integrator_state, F::clock, F::pair_list, F::flow,
                 F::rate},
                {F::pair_geometry, F::pair_state}};
    }
    PairStage stage = PairStage::refresh;
    double lub_max_gap = 0.5;
    model::ContactLaw law;

    void operator()(components::World& world) const;
};

}  // namespace systems
