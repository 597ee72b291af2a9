// repulsion.hpp: short-range exponential repulsion (physics.md 6) on every tracked pair:
// f_R = F_R(0) a_i a_j/(a_i + a_j) exp(-g/lambda) for g > 0, held at its contact value for g <= 0.
// Reads pair geometry/state, radii and the rate; writes the repulsive force magnitudes.
#pragma once

#include "engine/runtime/access.hpp"
#include "engine/model/laws.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct Repulsion {
    static constexpr std::string_view name = "repulsion";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::rate}, {F::repulsion_load}};
    }
    model::RepulsionLaw law;   // its scale is replaced by strength / World::control.rate
    double strength = 1.0;     // F_R(0) / F_0
    void operator()(components::World& world) const;
};

}  // namespace systems
