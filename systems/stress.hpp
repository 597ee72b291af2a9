// stress.hpp: bulk stress split by force origin (physics.md 9), in F_H / a^2:
// hydrodynamic = solvent 2D/(6 pi) + strain stresslets + stresslets of the strain-driven velocities;
// repulsive = sum sym(r F^R_i) + stresslets of repulsion-driven velocities;
// contact = sum sym(r F^C_i) (springs + dashpot with total velocities; with implicit springs the
//   spring force the solve used, physics.md 8.5) + stresslets of contact-driven velocities.
// With `rate_split` also the contact part's response to the repulsion-driven velocities, which with
// the repulsive part is all that does not scale with the rate (stress control, physics.md 8.7).
// Reads pair geometry/state, resistance, loads, the split solution; writes the stress.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct Stress {
    static constexpr std::string_view name = "stress";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::resistance, F::contact_load, F::repulsion_load,
                 F::linear_system, F::radius, F::flow, F::rate, F::stress_request},
                {F::stress}};
    }
    double volume = 1;   // cell volume (a^3); constant for both flows
    // always; or only when World::stress_request asks for the step's head or its corrector.
    enum class When { always, step_head, corrector };
    When when = When::always;
    bool rate_split = false;   // also Stress::contact_of_repulsion
    components::Stress components::World::*into = &components::World::stress;   // the corrector's rate: a scratch copy
    void operator()(components::World& world) const;
};

}  // namespace systems
