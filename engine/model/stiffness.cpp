#include "engine/model/stiffness.hpp"

#include <algorithm>
#include <cmath>

namespace model {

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

double auto_kn(double rate)
{
    const double grow = std::pow(std::max(rate / 0.02, 1.0), 2.5);
    return 1e4 * std::min(grow, 100.0);
}

double auto_spring_dt_bound(ContactIntegrator integrator, int stick_slip_iterations)
{
    if (integrator == ContactIntegrator::explicit_springs) return 1.0;
    return stick_slip_iterations > 0 ? 20.0 : 4.0;
}

}  // namespace model
