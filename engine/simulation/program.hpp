// program.hpp: the step program of a scene: its choices translated into the systems' options
// (systems/schedule.hpp), the one place where the scene meets the systems.
#pragma once

#include "engine/io/scene.hpp"
#include "engine/runtime/program.hpp"
#include "systems/schedule.hpp"
#include "components/world.hpp"

#include <memory>

namespace simulation {

systems::ScheduleOptions schedule_options(const io::Scene& scene);

// The program of `scene` over `world` (which must already hold particles, cell, flow).
std::unique_ptr<runtime::StepProgram> make_program(const io::Scene& scene, components::World& world,
                                                  bool serial = false);

}  // namespace simulation
