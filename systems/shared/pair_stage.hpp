// pair_stage.hpp: the stage of a step at which the pair update and the rolling update run
// (physics.md 8.3, 8.4), shared by both and by the schedule.
#pragma once

namespace systems {

enum class PairStage {
    refresh,      // geometry only; new contacts start with xi = 0 (t = 0 and after a rebuild)
    predictor,    // step 4: xi' = xi(t) + v_slip(V-; n(X)) dt; pairs tracked at t only
    corrector,    // step 7: xi = xi(t) + v_slip(Vbar; n(X')) dt for contacts present after step 4
    euler,        // 8.4: xi = xi(t) + v_slip(V; n(X)) dt
};

}  // namespace systems
