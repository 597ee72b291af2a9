// lubrication.hpp: pair resistance blocks (physics.md 4.5) for lubricated pairs (0 < h < h_max,
// regularised gap functions of 4.2) and for contact dashpots (5.3: constants zeta_c, ell_c),
// plus the imposed-strain forces and torques F^E, T^E (4.6) of lubricated pairs.
// Reads pair geometry/state and radii; writes the resistance blocks and the strain load.
#pragma once

#include "engine/runtime/access.hpp"
#include "engine/model/choices.hpp"
#include "engine/model/laws.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct Lubrication {
    static constexpr std::string_view name = "lubrication";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::flow}, {F::resistance}};
    }
    model::LubricationLaw law;
    void operator()(components::World& world) const;
};

}  // namespace systems
