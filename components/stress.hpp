// stress.hpp: bulk stress of the last evaluated state, split by force origin (physics.md 9),
// in hydrodynamic units (F_H / a^2); response functions in units of eta0 (physics.md 10).
#pragma once

#include <Eigen/Core>

namespace components {

struct ResponseFunctions {
    double kappa = 0, lambda0 = 0, lambda3 = 0, pressure = 0, angle = 0;  // angle in radians
    double sigma_d1d3 = 0, sigma_d2d3 = 0;  // vanish on average (checks)
};

struct Stress {
    Eigen::Matrix3d hydrodynamic = Eigen::Matrix3d::Zero();  // solvent + strain-driven
    Eigen::Matrix3d contact = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d repulsive = Eigen::Matrix3d::Zero();
    // Brownian forces only (physics.md 16): the thermal part, -kT div(R_SU R_FU^-1), from the
    // stresslets that the step's thermal force drives at its start and at its predicted state.
    Eigen::Matrix3d brownian = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d brownian_start = Eigen::Matrix3d::Zero();   // the start's stresslet (F_H a, summed)
    bool has_brownian = false;
    Eigen::Matrix3d total() const
    {
        Eigen::Matrix3d t = hydrodynamic + contact + repulsive;
        if (has_brownian) t += brownian;
        return t;
    }
    // Stress control only: the share of `contact` that the repulsion-driven velocities give (the
    // dashpots' resistance to them); with `repulsive` it is the part that does not scale with the rate.
    Eigen::Matrix3d contact_of_repulsion = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d rate_free() const { return repulsive + contact_of_repulsion; }
    bool valid = false;   // set when computed for the current state
    double rate = 0;      // eps_dot/eps_dot0 of the solve it is of (the units of the parts)

    // State observables evaluated with the stress (same configuration).
    int contacts = 0;          // pairs with h <= 0
    int sliding = 0;           // contacts at the Coulomb limit
    double max_overlap = 0;    // max(a_i + a_j - r) over pairs (a), >= 0
    double max_stretch = 0;    // max |xi| over contacts (a): the tangential spring's stretch
};

}  // namespace components
