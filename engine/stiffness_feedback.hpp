// stiffness_feedback.hpp: kn and kt from targets instead of a rule (physics.md 8.6).  Every output
// state's largest overlap and spring stretch enter the current window; once the window's strain is
// done, kn is multiplied by sqrt(largest overlap / overlap target) and kt by sqrt(largest stretch /
// stretch target), each factor clamped to [1/2, 2] and the stiffnesses to the feedback range.  A
// window without contacts leaves them as they are.  The feedback is a function of the output states
// alone and keeps its state in World::stiffness, which checkpoints carry, so resume stays bitwise.
#pragma once

#include "components/stiffness.hpp"
#include "engine/scene.hpp"

namespace engine {

struct StiffnessFeedback {
    bool kn_on = false, kt_on = false;
    double overlap_target = 0.003, stretch_target = 0.0025;
    double window = 0.1;   // strain

    static StiffnessFeedback of(const Scene& scene);
    bool active() const { return kn_on || kt_on; }
    // Adds the output state at `strain`; returns true when it closed a window that moved kn or kt.
    bool take(components::ContactStiffness& state, double strain, double overlap, double stretch) const;
};

// The stiffnesses a scene starts from, with an empty first window.
components::ContactStiffness initial_stiffness(const Scene& scene);

}  // namespace engine
