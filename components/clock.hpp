// clock.hpp: time and strain bookkeeping in hydrodynamic units (time 1/gamma_dot_ref).
#pragma once

#include <cstdint>

namespace components {

struct Clock {
    double time = 0;     // = strain gamma = gamma_dot_ref t
    double dt = 0;       // step in use (strain per step)
    std::int64_t step = 0;
};

}  // namespace components
