// gsd_snapshot.hpp: one snapshot as a frame of HOOMD-blue's GSD schema (version 1.4), and the
// cell's lattice split for it.  HOOMD boxes are upper triangular (a1 along x, a2 in the xy
// plane): the lattice B = [a1 a2 a3] is split B = Q R (Q a rotation, R upper triangular with a
// positive diagonal), R gives the box (Lx, Ly, Lz, xy, xz, yz), and a position x becomes
// R (f - 1/2) with f in [0, 1)^3 the fractional coordinates of Q^T x: the box is centred on the
// origin, and its lower corner is the lab cell's origin, rotated.  In
// simple shear Q is the identity: the Lees-Edwards cell is the box.  Each frame also carries
// configuration/step (the time step), the diameters, the types A (small) and B (large) and, as
// log chunks, the strain, the lab-frame lattice and Q (docs/outputs.md).
#pragma once

#include "components/world.hpp"
#include "engine/io/gsd_file.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace io {

inline constexpr std::uint32_t gsd_hoomd_schema = (1u << 16) | 4u;   // HOOMD schema 1.4

struct LatticeSplit {
    Eigen::Matrix3d rotation;     // Q
    Eigen::Matrix3d triangular;   // R, B = Q R
};

LatticeSplit split_lattice(const Eigen::Matrix3d& basis);

// x taken into the cell of `basis` with fractional coordinates in [low, low + 1).
Eigen::Vector3d into_cell(const Eigen::Matrix3d& basis, const Eigen::Matrix3d& inverse, const Eigen::Vector3d& x, double low);

std::vector<std::string> gsd_snapshot_names();
std::vector<GsdChunk> gsd_snapshot(const components::World& world);

}  // namespace io
