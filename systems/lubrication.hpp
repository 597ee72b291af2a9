// lubrication.hpp: pair resistance blocks (physics.md 4.5) for lubricated pairs (0 < h < h_max,
// regularised gap functions of 4.2) and for contact dashpots (5.3: constants zeta_c, ell_c),
// plus the imposed-strain forces and torques F^E, T^E (4.6) of lubricated pairs.
// Reads pair geometry/state and radii; writes the resistance blocks and the strain load.
#pragma once

#include "engine/access.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"

#include <string_view>

namespace systems {

struct LubricationLaw {
    engine::LubricationModel model = engine::LubricationModel::tangential;
    double delta = 1e-3;        // gap regularisation
    double h_max = 0.5;         // lubrication cutoff (reduced gap)
    double zeta_contact = 40;   // dashpot normal constant: 4 kn t_c, or 1/delta when t_c <= 0
    double ell_contact = 0;     // dashpot tangential constant ln(1/delta) (0 unless tangential)
};

// The law of a scene (kn resolved for its rate).
LubricationLaw make_lubrication_law(const engine::PhysicsSpec& physics, double kn);

struct Lubrication {
    static constexpr std::string_view name = "lubrication";
    static engine::Access access()
    {
        using F = engine::Field;
        return {{F::pair_geometry, F::pair_state, F::radius}, {F::resistance}};
    }
    LubricationLaw law;
    void operator()(engine::World& world) const;
};

}  // namespace systems
