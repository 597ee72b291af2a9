// repulsion.hpp: short-range exponential repulsion (physics.md 6) on every tracked pair:
// f_R = F_R(0) a_i a_j/(a_i + a_j) exp(-g/lambda) for g > 0, held at its contact value for g <= 0.
// Reads pair geometry/state, radii and the rate; writes the repulsive force magnitudes.
#pragma once

#include "runtime/access.hpp"
#include "model/choices.hpp"
#include "components/world.hpp"

#include <string_view>

namespace systems {

struct RepulsionLaw {
    double scale = 50;      // F_R(0) / F_H = 1 / rate
    double length = 0.02;   // lambda (a)
    model::RepulsionPrefactor prefactor = model::RepulsionPrefactor::derjaguin;

    // Magnitude for radii ai, aj and surface gap g (a).
    double force(double ai, double aj, double g) const;
    // Potential U(g) with f_R = -dU/dr (the force on j along +n is f_R).
    double potential(double ai, double aj, double g) const;
};

struct Repulsion {
    static constexpr std::string_view name = "repulsion";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::rate}, {F::repulsion_load}};
    }
    RepulsionLaw law;   // its scale is replaced by 1 / World::control.rate
    void operator()(components::World& world) const;
};

}  // namespace systems
