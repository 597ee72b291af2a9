// solution_velocities.hpp: the particles' non-affine velocities from the columns of the latest
// solution, shared by the solve and by stress control, which rescales a column after it.
#pragma once

#include "components/world.hpp"

namespace systems {

// Total velocities and the stage's warm starts (0: a step's first solve, 1: the corrector's)
// from Linear::solution, summed over its columns.
void take_solution(components::World& world, int stage);

}  // namespace systems
