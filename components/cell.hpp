// cell.hpp: the deforming periodic cell (physics.md 3): lattice vectors as columns of `basis`.
// Simple shear: Lees-Edwards shift; planar extension: Kraynik-Reinelt strain since the last remap;
// mixed planar flows (0 < beta3 < 1): the generalised Kraynik-Reinelt lattice of physics.md 3.4.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace components {

enum class CellKind : std::uint8_t { lees_edwards, kraynik_reinelt, mixed };

struct Cell {
    CellKind kind = CellKind::lees_edwards;
    double lx = 0, ly = 0, lz = 0;   // undeformed edges (a); KR requires lx == ly
    Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();  // columns L1, L2, L3 (a)
    Eigen::Matrix3d basis_inverse = Eigen::Matrix3d::Identity();
    double shift = 0;                // Lees-Edwards Delta in [0, lx) (a)
    double eps_since_remap = 0;      // Kraynik-Reinelt (and mixed) strain eps_dot t since the last remap
    double beta3 = 0;                // mixed: the flow's vorticity parameter, 0 <= beta3 < 1
    Eigen::Matrix3d basis0 = Eigen::Matrix3d::Identity();   // mixed: the lattice at each period's start
    Eigen::Matrix3d reduced = Eigen::Matrix3d::Identity();  // mixed: Gauss-reduced basis of the current lattice
    Eigen::Matrix3d reduced_inverse = Eigen::Matrix3d::Identity();
    std::int64_t remaps = 0;         // number of lattice remaps so far

    double volume() const { return lx * ly * lz; }
};

}  // namespace components
