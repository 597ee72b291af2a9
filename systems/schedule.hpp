// schedule.hpp: the one file that knows every system; it wires the step graph of a scene
// (design.md 6): the systems the scene needs, and the edges of the data dependencies.
#pragma once

#include "runtime/program.hpp"
#include "io/scene.hpp"
#include "components/world.hpp"

#include <memory>

namespace systems {

// Builds the program for `scene` over `world` (which must already hold particles, cell, flow).
std::unique_ptr<runtime::StepProgram> make_program(const io::Scene& scene, components::World& world,
                                                  bool serial = false);

}  // namespace systems
