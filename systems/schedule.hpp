// schedule.hpp: the one file that knows every system; it wires the step graph of a scene
// (design.md 6): the systems the options need, and the edges of the data dependencies.
// The options are the scene's choices as the systems take them; engine/simulation translates
// a scene into them, so that no system reads the scene itself.
#pragma once

#include "engine/model/choices.hpp"
#include "engine/model/laws.hpp"
#include "engine/runtime/program.hpp"
#include "components/stiffness.hpp"
#include "components/world.hpp"

#include <memory>
#include <optional>

namespace systems {

struct ScheduleOptions {
    // Physics (physics.md 5-8).
    model::LubricationChoice lubrication;
    double drag = 1.0;
    bool repulsion = true;
    double repulsion_length = 0.02;
    model::RepulsionPrefactor repulsion_prefactor = model::RepulsionPrefactor::derjaguin;
    bool contacts = true;
    double mu_static = 1.0, mu_dynamic = 1.0;
    model::FrictionLaw friction_law = model::FrictionLaw::coulomb;
    double critical_load = 1.0;                       // F_CL in the rate's force unit (critical-load laws)
    double max_tangential_force = 1.0;                // F_t,max in the rate's force unit (bounded law)
    double cohesion = 0.0;                            // F_c in the rate's force unit (contacts only)
    double mu_rolling = 0.0, mu_twisting = 0.0;       // rolling and twisting resistance (physics.md 5.8), 0 = none
    std::optional<double> kr, kw;                     // their stiffnesses; none: the kt in use
    bool brownian = false;                            // thermal forces, kT = F_0 a (physics.md 16)
    std::uint64_t brownian_seed = 1;
    double repulsion_strength = 1.0;                  // F_R(0) in F_0 (1 but with Brownian forces)
    components::ContactStiffness initial_stiffness;   // the stiffnesses the run starts from
    bool stress_control = false;                      // some stage holds the stress: rate control is wired
    // Numerics (physics.md 8-9, 14).
    model::Integrator integrator = model::Integrator::predictor_corrector;
    model::ContactIntegrator contact_integrator = model::ContactIntegrator::implicit_springs;
    double spring_dt_bound = 4.0;                     // dt <= bound / Lambda, 0 = none
    int stick_slip_iterations = 8;                    // re-solves per stage while the stick/slip states change
    double disp_max = 1e-3, dt_min = 0.0, dt_max = 2e-4;
    std::optional<double> fixed_dt;
    double skin = 0.2;
    model::Ordering ordering = model::Ordering::automatic;
    model::Solver solver = model::Solver::automatic;
    double solver_tolerance = 1e-4;
    int refactor_iterations = 8;
    int switch_iterations = 0;
    bool elide = true;
};

// Builds the program for `options` over `world` (which must already hold particles, cell, flow).
std::unique_ptr<runtime::StepProgram> make_program(const ScheduleOptions& options, components::World& world,
                                                  bool serial = false);

}  // namespace systems
