// interactions.hpp: per-pair results of the force systems, struct-of-arrays.
// Resistance blocks act on (Delta U, Delta Omega) in hydrodynamic units (physics.md 4.5, 5.3);
// right-hand-side entries are forces/torques on (i, j) as 12-vectors (F_i, T_i, F_j, T_j),
// split by force origin so that the solve can split the velocity (physics.md 9).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace components {

using Block6 = Eigen::Matrix<double, 6, 6>;
using PairLoad = Eigen::Matrix<double, 12, Eigen::Dynamic>;

struct Interactions {
    // Written by lubrication (lubricated pairs and contact dashpots; zero otherwise).
    std::vector<Block6> block_ii, block_ij, block_jj;  // R^ii, R^ij, R^jj of the pair
    std::vector<double> zeta, ell;                     // gap functions in use (0 when inactive)
    PairLoad load_strain;                              // F^E, T^E (lubricated pairs)

    // Written by contacts: springs plus the dashpot's affine part; spring magnitudes for output.
    PairLoad load_contact;
    Eigen::Matrix3Xd spring_force_i;                   // -f_n n + f_t, force on i
    std::vector<double> spring_normal;                 // f_n >= 0
    // Implicit springs only (physics.md 8.5; empty otherwise): per contact the stiffnesses
    // kn abar and kt abar (0 when sliding) of K, and K (V_aff - V_ref) for the solve's load.
    std::vector<double> stiffness_normal, stiffness_tangential;
    Eigen::Matrix3Xd stiffness_direction;   // a sliding contact's direction t inside a stick-slip iteration, else 0
    bool has_direction = false;             // some column of stiffness_direction is non-zero
    PairLoad stiffness_load;

    // Written by repulsion.
    std::vector<double> repulsion;                     // f_R >= 0 (force on i is -f_R n)

    // Each writer sizes only its own arrays, so the three force systems can run side by side.
    void resize_resistance(std::size_t n)
    {
        block_ii.assign(n, Block6::Zero());
        block_ij.assign(n, Block6::Zero());
        block_jj.assign(n, Block6::Zero());
        zeta.assign(n, 0.0);
        ell.assign(n, 0.0);
        load_strain.setZero(12, static_cast<Eigen::Index>(n));
    }
    void resize_contact(std::size_t n)
    {
        load_contact.setZero(12, static_cast<Eigen::Index>(n));
        spring_force_i.setZero(3, static_cast<Eigen::Index>(n));
        spring_normal.assign(n, 0.0);
    }
    void resize_stiffness(std::size_t n)
    {
        stiffness_normal.assign(n, 0.0);
        stiffness_tangential.assign(n, 0.0);
        stiffness_direction.setZero(3, static_cast<Eigen::Index>(n));
        has_direction = false;
        stiffness_load.setZero(12, static_cast<Eigen::Index>(n));
    }
    bool has_stiffness(std::size_t pairs) const { return stiffness_normal.size() == pairs && pairs > 0; }
    void resize_repulsion(std::size_t n) { repulsion.assign(n, 0.0); }
};

}  // namespace components
