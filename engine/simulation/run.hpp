// run.hpp: the loop of one run (design.md 1): initialise at t = 0, step with the adaptive dt
// to each output time exactly, write samples, snapshots and the summary; progress on a
// terminal (strain done, speed, time left) or plain periodic log lines otherwise; checkpoints,
// resume and the checks that stop a run going bad.
#pragma once

#include "engine/runtime/program.hpp"
#include "engine/io/scene.hpp"
#include "components/world.hpp"

#include <functional>
#include <string>
#include <iosfwd>

namespace simulation {

struct RunOptions {
    bool resume = false;                        // continue from the run folder's checkpoint if it has one
    bool retune = false;                        // resume: the scene's [numerics] may differ from the checkpoint's
    std::string resume_key;                     // resume to a longer strain: the checkpoint's key (extension.hpp)
    bool from_state = false;                    // a fresh run from the world's stepped state, not from t = 0
    std::function<bool()> stop_requested;       // checked between steps (default: a signal arrived)
    std::function<void(components::World&)> after_step;     // tests: inject faults after each step; Python: progress, Ctrl-C
    bool terminal_progress = true;              // a terminal on stderr shows a progress line (else: the log)
};

enum class RunStatus { complete, interrupted };

struct RunResult {
    RunStatus status = RunStatus::complete;
    double resumed_from = -1;                   // strain of the loaded checkpoint, -1 for a fresh start
    long steps = 0;
    double wall_seconds = 0;
    double kappa_mean = 0, kappa_sem = 0;
    double max_overlap = 0;   // largest contact overlap over all samples (a)
};

// Runs the scene's strain on `world` with `program`, writing into scene.output.dir, with a
// checkpoint every output.checkpoint_interval of strain.  Between steps it checks the state
// (finite positions and loads, overlaps within numerics.max_overlap); a failure throws
// NumericalFailure after the last good state (the latest output time) is written as the
// checkpoint.  When stop_requested() turns true it checkpoints the current state and returns
// with status interrupted.
RunResult run(const io::Scene& scene, components::World& world, runtime::StepProgram& program, std::ostream& log,
              const RunOptions& options = {});

}  // namespace simulation
