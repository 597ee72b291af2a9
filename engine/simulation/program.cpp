#include "engine/simulation/program.hpp"

namespace simulation {

systems::ScheduleOptions schedule_options(const io::Scene& scene)
{
    const auto& ph = scene.physics;
    const auto& nu = scene.numerics;
    systems::ScheduleOptions o;
    o.lubrication = io::lubrication_choice(ph);
    o.drag = ph.drag;
    o.repulsion = ph.repulsion;
    o.repulsion_length = ph.repulsion_length;
    o.repulsion_prefactor = ph.repulsion_prefactor;
    o.contacts = ph.contacts;
    o.mu_static = ph.mu_static;
    o.mu_dynamic = ph.mu_dynamic;
    o.friction_law = ph.friction;
    o.critical_load = ph.critical_load;
    o.max_tangential_force = ph.max_tangential_force;
    o.cohesion = ph.cohesion;
    o.mu_rolling = ph.mu_rolling;
    o.kr = ph.kr;
    o.mu_twisting = ph.mu_twisting;
    o.kw = ph.kw;
    o.brownian = ph.brownian;
    o.brownian_seed = ph.brownian_seed;
    o.repulsion_strength = ph.repulsion_strength;
    o.initial_stiffness = io::initial_stiffness(scene);
    for (const io::Stage& stage : io::run_stages(scene))
        o.stress_control = o.stress_control || stage.control == model::Control::stress;
    o.integrator = nu.integrator;
    o.contact_integrator = nu.contact_integrator;
    o.spring_dt_bound = io::resolved_spring_dt_bound(scene);
    o.stick_slip_iterations = nu.stick_slip_iterations;
    o.disp_max = nu.disp_max;
    o.dt_min = nu.dt_min;
    o.dt_max = nu.dt_max;
    o.fixed_dt = nu.fixed_dt;
    o.skin = nu.skin;
    o.ordering = nu.ordering;
    o.solver = nu.solver;
    o.solver_tolerance = nu.solver_tolerance;
    o.refactor_iterations = nu.refactor_iterations;
    o.switch_iterations = nu.switch_iterations;
    o.elide = nu.elide;
    return o;
}

std::unique_ptr<runtime::StepProgram> make_program(const io::Scene& scene, components::World& world, bool serial)
{
    return systems::make_program(schedule_options(scene), world, serial);
}

}  // namespace simulation
