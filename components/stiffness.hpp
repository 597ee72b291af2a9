// stiffness.hpp: the contact stiffnesses in use and the state of their feedback (physics.md 8.6).
// The contact law reads kn, kt from here; with the feedback on, the run loop moves them once per
// window from the largest overlap and spring stretch of the window's output states.
#pragma once

#include <cstdint>

namespace components {

struct ContactStiffness {
    double kn = 0, kt = 0;          // F_H, in use
    double window_start = 0;        // strain at which the current window began
    double largest_overlap = 0;     // over the window's output states (a)
    double largest_stretch = 0;     // |xi| of a contact (a)
    std::uint64_t adjustments = 0;  // windows closed so far that changed kn or kt
};

}  // namespace components
