// stiffness.hpp: the contact stiffnesses' rules (physics.md 8.5, 8.6).  The feedback sets kn and kt
// from targets instead of a rule.  Every output
// state's largest overlap and spring stretch enter the current window; once the window's strain is
// done, kn is multiplied by sqrt(largest overlap / overlap target) and kt by sqrt(largest stretch /
// stretch target), each factor clamped to [1/2, 2] and the stiffnesses to the feedback range.  A
// window without contacts leaves them as they are.  The feedback is a function of the output states
// alone and keeps its state in World::stiffness, which checkpoints carry, so resume stays bitwise.
#pragma once

#include "components/stiffness.hpp"
#include "engine/model/choices.hpp"

namespace model {

struct StiffnessFeedback {
    bool kn_on = false, kt_on = false;
    double overlap_target = 0.003, stretch_target = 0.0025;
    double window = 0.1;   // strain

    bool active() const { return kn_on || kt_on; }
    // Adds the output state at `strain`; returns true when it closed a window that moved kn or kt.
    bool take(components::ContactStiffness& state, double strain, double overlap, double stretch) const;
};

// The rate rule for kn: 1e4 F_H up to rate 0.02, rising as rate^2.5 to 1e5 at 0.05 and capped
// at 1e6.  With auto_stiffness = "rate" it is kn; with "feedback" the value the feedback starts from.
double auto_kn(double rate);

// The range the feedback keeps kn in (F_H); kt stays in half of it.
inline constexpr double feedback_kn_min = 1e4, feedback_kn_max = 1e7;

// The largest spring rate times dt of each contact integrator by default (physics.md 8.5):
// explicit 1 (half its stability limit); implicit with the stick-slip iteration 20, without it 4:
// where the step error of kappa(strain) stays within 2 % (docs/performance.md: it grows with
// kt·M_t·dt, not with dt alone).
double auto_spring_dt_bound(ContactIntegrator integrator, int stick_slip_iterations);

}  // namespace model
