// world.hpp: components::World owns every component of one simulation (design.md 1).
#pragma once

#include "components/brownian.hpp"
#include "components/cell.hpp"
#include "components/clock.hpp"
#include "components/contact_trial.hpp"
#include "components/control.hpp"
#include "components/flow.hpp"
#include "components/integrator_state.hpp"
#include "components/interactions.hpp"
#include "components/linear.hpp"
#include "components/microstructure.hpp"
#include "components/pairs.hpp"
#include "components/rolling.hpp"
#include "components/stiffness.hpp"
#include "components/particles.hpp"
#include "components/stress.hpp"

#include <cstdint>

namespace components {

struct NeighbourBookkeeping {
    Eigen::Matrix3Xd position_at_build;   // unwrapped displacement reference
    double list_cutoff = 0;               // r_c + skin of the largest pair (a)
    components::Cell cell_at_build;       // the cell when the list was built
    std::uint64_t rebuilds = 0;
    bool rebuilt_this_step = false;
};

// Which stresses a step computes: set by the step program before each step, read by the stress
// nodes (the step's head at its state, the corrector's for stress control).
struct StressRequest {
    bool head = false;
    bool corrector = false;
};

struct World {
    components::Particles particles;
    components::Pairs pairs;
    components::ParticlePairs particle_pairs;
    components::Interactions interactions;
    components::Cell cell;
    components::Flow flow;
    components::Linear linear;
    components::Stress stress;
    components::Stress corrector_stress;   // stress control: the corrector's state, for its rate only
    components::ContactStiffness stiffness;
    components::ContactTrial contact_trial;
    components::Microstructure microstructure;
    components::Clock clock;
    components::IntegratorState integrator;
    NeighbourBookkeeping neighbours;
    StressRequest stress_request;
    components::Brownian brownian;
    components::Rolling rolling;           // rolling and twisting springs (empty unless the scene has them)
    components::RateControl control;   // the rate; F_R(0) / F_H = 1 / rate (physics.md 1)
};

}  // namespace components
