#include "engine/stiffness_feedback.hpp"

#include <algorithm>
#include <cmath>

namespace engine {

namespace {

// Overlap and stretch scale as force / stiffness, so target / measured is the full correction;
// its square root halves the log error each window while passing on only half of one window's
// scatter, and the clamp bounds the jump of the contact forces at an adjustment.
double moved(double k, double measured, double target, double lo, double hi)
{
    if (!(measured > 0)) return k;
    const double factor = std::clamp(std::sqrt(measured / target), 0.5, 2.0);
    return std::clamp(k * factor, lo, hi);
}

}  // namespace

StiffnessFeedback StiffnessFeedback::of(const Scene& scene)
{
    StiffnessFeedback f;
    f.kn_on = scene.physics.contacts && kn_feedback(scene);
    f.kt_on = f.kn_on && kt_feedback(scene) && scene.physics.mu_static > 0;
    f.overlap_target = scene.physics.overlap_target;
    f.stretch_target = scene.physics.stretch_target;
    f.window = scene.physics.stiffness_window;
    return f;
}

bool StiffnessFeedback::take(components::ContactStiffness& s, double strain, double overlap, double stretch) const
{
    if (!active()) return false;
    s.largest_overlap = std::max(s.largest_overlap, overlap);
    s.largest_stretch = std::max(s.largest_stretch, stretch);
    if (strain < s.window_start + window - 1e-9) return false;
    const double kn = kn_on ? moved(s.kn, s.largest_overlap, overlap_target, feedback_kn_min, feedback_kn_max) : s.kn;
    const double kt = kt_on ? moved(s.kt, s.largest_stretch, stretch_target, 0.5 * feedback_kn_min,
                                    0.5 * feedback_kn_max)
                            : s.kt;
    s.window_start = strain;
    s.largest_overlap = s.largest_stretch = 0;
    if (kn == s.kn && kt == s.kt) return false;
    s.kn = kn;
    s.kt = kt;
    ++s.adjustments;
    return true;
}

components::ContactStiffness initial_stiffness(const Scene& scene)
{
    components::ContactStiffness s;
    s.kn = resolved_kn(scene);
    s.kt = resolved_kt(scene);
    return s;
}

}  // namespace engine
