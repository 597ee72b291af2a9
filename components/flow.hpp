// flow.hpp: the imposed planar flow (physics.md 2) in hydrodynamic units (gamma_dot_ref = 1).
#pragma once

#include <Eigen/Core>

namespace components {

struct Flow {
    Eigen::Matrix3d grad_u = Eigen::Matrix3d::Zero();  // L, u_inf = L x
    Eigen::Matrix3d strain_rate = Eigen::Matrix3d::Zero();  // D = (L + L^T)/2 (eigenvalues +-1/2)
    Eigen::Vector3d omega_inf = Eigen::Vector3d::Zero();    // ambient angular velocity
    Eigen::Vector3d d1 = Eigen::Vector3d::UnitX();  // extension axis
    Eigen::Vector3d d2 = Eigen::Vector3d::UnitY();  // compression axis
    Eigen::Vector3d d3 = Eigen::Vector3d::UnitZ();  // neutral axis
    double eps_dot = 0.5;   // largest eigenvalue of D
    double beta3 = 0;       // vorticity parameter: 1 shear, 0 extension
};

}  // namespace components
