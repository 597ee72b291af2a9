// brownian.hpp: the thermal force of the step (physics.md 16), drawn at the step's start from
// the resistance of the state there and held through both solves of the step.
#pragma once

#include <Eigen/Core>

#include <cstdint>

namespace components {

struct Brownian {
    std::uint64_t seed = 1;       // the run's random streams (model::RandomNumbers)
    // Per particle (F, T) in F_H and F_H a, 6 x n; empty until a step draws one.
    Eigen::Matrix<double, 6, Eigen::Dynamic> force;
    bool drawn = false;           // force is the current step's: its solves take it (the state's own solves do not)
    // Per pair the 12-vector its resistance block contributes (scratch of the draw, gathered per particle).
    Eigen::Matrix<double, 12, Eigen::Dynamic> pair_force;
};

}  // namespace components
