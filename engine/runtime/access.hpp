// access.hpp: the fields a system may read or write, so the pipeline can prove that systems
// running side by side never write the same field or write what the other reads.
#pragma once

#include <initializer_list>
#include <string_view>
#include <vector>

namespace runtime {

enum class Field {
    position, radius, velocity, cell, clock, pair_list, pair_geometry, pair_state,
    resistance, contact_load, repulsion_load, linear_system, stress, integrator_state,
    flow,              // the imposed flow: read by many, written by none during a step
    neighbour_state,   // the neighbour list's build record (when to rebuild)
    rate,              // the rate of the state and what holds it (World::control)
    stress_request,    // which stresses a step computes (World::stress_request): set between steps
    contact_trial,     // the stick-slip iteration's contact states inside one solve stage (World::contact_trial)
    brownian,          // the step's thermal force and its stresslet at the step's start (World::brownian)
    rolling_state,     // the rolling and twisting springs (World::rolling: roll, twist, their limits, keys)
    rolling_load,      // their torques and stiffnesses (World::rolling: torque, stiffness_*)
};

std::string_view field_name(Field f);

struct Access {
    std::vector<Field> reads;
    std::vector<Field> writes;
};

}  // namespace runtime
