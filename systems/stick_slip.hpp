// stick_slip.hpp: one pass of the stick-slip iteration of a solve stage (physics.md 8.5).  From
// the velocities the stage's solve just gave, each contact's spring at the step's end is found
// as the pair update will find it (the trial), and the Coulomb law decides whether it sticks or
// slides there.  Where that differs from what the solve assumed, the contact takes the trial's
// state for the next solve: a sliding contact the force at the cone's edge along the trial spring
// (with a stiffness across its direction only), a sticking one its spring's stiffness about the
// linearisation's base.  Returns how many contacts changed state (or turned a sliding force by
// more than the tolerance); 0 means the solve's velocities are consistent with the law.  Marks
// the contacts whose forces change (ContactTrial::touched), for the re-solve's partial assembly.
// Reads pair geometry/state, velocities, radii, the flow, the step's start and the trial; writes the trial.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"
#include "engine/model/laws.hpp"

#include <cstddef>
#include <string_view>

namespace systems {

struct StickSlip {
    static constexpr std::string_view name = "stick_slip";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::velocity, F::integrator_state, F::flow,
                 F::rate, F::contact_trial},
                {F::contact_trial}};
    }
    model::ContactLaw law;
    bool corrector = false;            // the corrector's stage: the spring follows the averaged velocities
    double turn_tolerance = 0.1;       // a sliding direction that turns by more than this (radians) counts

    std::size_t operator()(components::World& world) const;
};

// Leave the iteration: the contact law reads the pair state again.
inline void end_stick_slip(components::World& world)
{
    world.contact_trial.active = false;
    world.contact_trial.partial = false;
}

}  // namespace systems
