// integrate.hpp: the moves of the time integrators (physics.md 8).
// StepStart (8.3 steps 1-2, 8.4): keep the state at t, choose dt from disp_max (8.1), clipped
//   to the next output/end time and to the next Kraynik-Reinelt remap (StepSize chooses it
//   before the solve instead when the springs are implicit, 8.5).
// PredictorMove (step 3): X' = X + U^- dt.   CorrectorMove (step 6): X + (U^- + U^+) dt / 2,
// remap when due, wrap.   EulerMove (8.4): X + U dt, remap, wrap.
#pragma once

#include "engine/runtime/access.hpp"
#include "engine/model/choices.hpp"
#include "components/world.hpp"

#include <optional>
#include <string_view>

namespace systems {

struct StepControl {
    double disp_max = 1e-3;
    double dt_min = 0, dt_max = 0;     // 0 = no clamp
    double spring_dt_max = 0;          // explicit springs: the step that resolves them (8.5); 0 = none
    std::optional<double> fixed_dt;
};

// The adaptive step of 8.1 before clipping (the velocities of the latest solve).
double adaptive_dt(const components::World& world, const StepControl& control);

// dt_pending: the adaptive step clipped to the next output/end time and the next remap.
void choose_step(components::World& world, const StepControl& control);

// Implicit springs (8.5): the step is chosen before the step's first solve, which needs it, from
// the velocities of the solve before (the previous corrector's, or the solve at t = 0).
struct StepSize {
    static constexpr std::string_view name = "step_size";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::velocity, F::pair_state, F::cell, F::clock, F::flow}, {F::integrator_state}};
    }
    StepControl control;
    void operator()(components::World& world) const { choose_step(world, control); }
};

struct StepStart {
    static constexpr std::string_view name = "step_start";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::position, F::velocity, F::pair_geometry, F::pair_state, F::cell, F::clock, F::flow}, {F::integrator_state}};
    }
    StepControl control;
    bool choose = true;   // false: StepSize chose dt before the solve
    void operator()(components::World& world) const;
};

struct PredictorMove {
    static constexpr std::string_view name = "predictor_move";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::integrator_state, F::flow}, {F::position}};
    }
    void operator()(components::World& world) const;
};

struct CorrectorMove {
    static constexpr std::string_view name = "corrector_move";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::integrator_state, F::velocity, F::flow}, {F::position, F::cell}};
    }
    void operator()(components::World& world) const;
};

struct EulerMove {
    static constexpr std::string_view name = "euler_move";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::integrator_state, F::flow}, {F::position, F::cell}};
    }
    void operator()(components::World& world) const;
};

}  // namespace systems
