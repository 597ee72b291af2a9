// deform.hpp: advance the clock and the deforming cell by the chosen step (physics.md 8.2):
// t += dt; Lees-Edwards shift or Kraynik-Reinelt strain advanced (the remap itself happens
// after the corrector move, see integrate.hpp).
// Reads the flow and the pending dt; writes cell and clock.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct Deform {
    static constexpr std::string_view name = "deform";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::integrator_state, F::flow}, {F::cell, F::clock}};
    }
    void operator()(components::World& world) const;
};

}  // namespace systems
