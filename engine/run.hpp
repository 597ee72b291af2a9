// run.hpp: the loop of one run (design.md 1): initialise at t = 0, step with the adaptive dt
// to each output time exactly, write samples, snapshots and the summary; progress on a
// terminal (strain done, speed, time left) or plain periodic log lines otherwise.
#pragma once

#include "engine/program.hpp"
#include "engine/scene.hpp"
#include "engine/world.hpp"

#include <iosfwd>

namespace engine {

struct RunResult {
    long steps = 0;
    double wall_seconds = 0;
    double kappa_mean = 0, kappa_sem = 0;
    double max_overlap = 0;   // largest contact overlap over all samples (a)
};

// Runs the scene's strain on `world` with `program`, writing into scene.output.dir.
RunResult run(const Scene& scene, World& world, StepProgram& program, std::ostream& log);

}  // namespace engine
