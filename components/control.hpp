// control.hpp: the rate of the state and what holds it (physics.md 8.7).  Internal units are
// those of the current rate: the repulsion amplitude is F_R(0)/F_H = 1/rate, everything else
// in hydrodynamic units does not depend on the rate.
#pragma once

#include <cstdint>

namespace components {

struct RateControl {
    double rate = 0.02;          // eps_dot / eps_dot0 of the latest solve
    double stress_target = 0;    // > 0: each solve takes the rate that gives eps_dot kappa = target
                                 // (F_R(0)/a^2); 0: the rate is held
    std::int64_t floored = 0;    // stress control: solves whose rate was held at rate_floor
};

// Below this the target is out of reach (the repulsive stress alone exceeds it, or the state
// resists no strain): the rate is held there and the solve counted.
inline constexpr double rate_floor = 1e-5;

}  // namespace components
