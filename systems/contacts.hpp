// contacts.hpp: contact forces (physics.md 5.2-5.4): normal and tangential springs with their
// torques, and the affine part of the dashpot (-R_d applied to the pair's affine motion),
// collected as the contact right-hand side of the solve.
// Reads pair geometry/state and radii; writes the contact load and spring forces.
#pragma once

#include "engine/access.hpp"
#include "engine/world.hpp"
#include "systems/shared/laws.hpp"

#include <string_view>

namespace systems {

struct Contacts {
    static constexpr std::string_view name = "contacts";
    static engine::Access access()
    {
        using F = engine::Field;
        return {{F::pair_geometry, F::pair_state, F::radius}, {F::contact_load}};
    }
    ContactLaw law;
    LubricationLaw dashpot;   // zeta_contact, ell_contact
    void operator()(engine::World& world) const;
};

}  // namespace systems
