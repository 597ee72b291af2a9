// schedule.hpp: the one file that knows every system; it wires the step graph of a scene
// (design.md 6): the systems the scene needs, and the edges of the data dependencies.
#pragma once

#include "engine/program.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"

#include <memory>

namespace systems {

// Builds the program for `scene` over `world` (which must already hold particles, cell, flow).
std::unique_ptr<engine::StepProgram> make_program(const engine::Scene& scene, engine::World& world,
                                                  bool serial = false);

}  // namespace systems
