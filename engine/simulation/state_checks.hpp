// state_checks.hpp: the checks between steps that stop a run going bad (style.md 9): finite
// positions, velocities and pair forces, and no contact overlap beyond numerics.max_overlap
// (a fraction of the smaller radius).  O(N + pairs), serial.
#pragma once

#include "engine/io/scene.hpp"
#include "components/world.hpp"

namespace simulation {

// Throws NumericalFailure naming the step, strain, particles and quantity.
void check_state(const components::World& world, const io::Scene& scene);

}  // namespace simulation
