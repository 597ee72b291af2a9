// integrator_state.hpp: what a predictor-corrector step keeps from its start (physics.md 8.3).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace components {

struct IntegratorState {
    Eigen::Matrix3Xd position_start;     // X at t
    Eigen::Matrix3Xd velocity_pred;      // Delta U^- (non-affine)
    Eigen::Matrix3Xd omega_pred;         // Delta Omega^-
    Eigen::Matrix3Xd pair_r_start;       // r_ij(X) of every pair
    Eigen::Matrix3Xd pair_shift_start;   // s(t) of every pair
    Eigen::Matrix3Xd pair_normal_start;  // n(X)
    Eigen::Matrix3Xd xi_start;           // springs at t
    std::vector<std::uint8_t> contact_start, sliding_start, tracked_start;
    double dt_pending = 0;               // the step chosen by the predictor
    double next_stop = 0;                // next output time or end of run (strain): dt is clipped to it
    bool landed_on_stop = false;         // the last step ended exactly on next_stop
};

}  // namespace components
