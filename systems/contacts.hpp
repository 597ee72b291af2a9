// contacts.hpp: contact forces (physics.md 5.2-5.4, 5.7): normal and tangential springs with their
// torques, the cohesive force, and the affine part of the dashpot (-R_d applied to the pair's affine motion),
// collected as the contact right-hand side of the solve.  With implicit springs (physics.md 8.5)
// also each contact's stiffness and K (V_aff - V_ref): V_ref = 0 for the forces that start a step,
// the predictor's total velocities for the corrector's forces (`corrector`).
// Inside a stick-slip iteration (stick_slip.hpp) the contacts take the trial's states and springs.
// Reads pair geometry/state, radii, the flow and (corrector) the step's start; writes the contact
// load, spring forces and stiffnesses.
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"
#include "engine/model/laws.hpp"

#include <string_view>

namespace systems {

struct Contacts {
    static constexpr std::string_view name = "contacts";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::radius, F::integrator_state, F::flow, F::rate,
                 F::contact_trial},
                {F::contact_load}};
    }
    model::ContactLaw law;
    model::LubricationLaw dashpot;   // zeta_contact, ell_contact
    bool implicit_springs = false;
    bool corrector = false;
    void operator()(components::World& world) const;
};

// The fastest relaxation rate of a contact's springs under explicit integration (physics.md 8.5):
// max(kt abar M_t, kn abar M_n) with M_t, M_n the relative tangential and normal mobilities of the
// two spheres in contact alone (drag and the contact dashpot), and with rolling or twisting
// resistance their springs' rates through the rolling and twisting mobilities.  Every other pair
// only adds resistance, so these bound the mobilities in any suspension; the explicit scheme is
// stable while dt times this rate stays below 2.
struct SpringRate {
    double rate = 0;           // 1 / time
    double tangential = 0;     // kt abar M_t
    double rolling = 0;        // the faster of kr abar M_r and kw abar M_w (rolling and twisting, physics.md 5.8)
    double mobility_t = 0, mobility_n = 0;
};
SpringRate spring_rate(double ai, double aj, const model::ContactLaw& law, const model::LubricationLaw& dashpot, double drag);

}  // namespace systems
