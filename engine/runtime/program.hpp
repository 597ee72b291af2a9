// program.hpp: what simulation::run needs from the step graph that systems/schedule builds
// (runtime never includes systems).  Protocol: initialise() once at t = 0 (pairs, contacts,
// coefficients), then step() repeatedly; evaluate() solves at the current state and computes
// the stress (used at t = 0 and at the end); request_stress() makes the next step's predictor
// solve also compute the stress (an output time was reached exactly); observe() samples the
// microstructure at an output state; restore() resumes from a loaded checkpoint (with the
// stiffnesses it holds).
#pragma once

#include "components/world.hpp"

#include <string>
#include <utility>
#include <vector>

namespace runtime {

class StepProgram {
public:
    virtual ~StepProgram() = default;
    virtual void initialise(components::World& world) = 0;
    virtual void evaluate(components::World& world) = 0;
    virtual void step(components::World& world) = 0;
    virtual void request_stress(bool on) = 0;
    // Microstructure of the current state: the layer order always, and one more frame of the
    // histograms when `accumulate` (inside the averaging window).
    virtual void observe(components::World& world, bool accumulate) = 0;
    // After a checkpoint was loaded into the world: recompute what the checkpoint leaves out
    // (the pair forces, the solver's factor) exactly as the interrupted run held them.
    virtual void restore(components::World& world) = 0;
    // World::stiffness changed between two steps (physics.md 8.6): the laws take the new kn, kt
    // and the pair forces of the current state are recomputed with them.
    virtual void stiffness_changed(components::World& world) = 0;
    // World::control changed between two steps (a stage of a sequence began): the pair forces of
    // the current state are recomputed at its rate.
    virtual void control_changed(components::World& world) = 0;
    // Lines the run prints once before it starts (settings that give an unresolved answer).
    virtual std::vector<std::string> warnings() const { return {}; }
    virtual std::string schedule_dot() const = 0;
    // Seconds per system (node name) spent in step() since construction.
    virtual std::vector<std::pair<std::string, double>> step_timings() const = 0;
};

}  // namespace runtime
