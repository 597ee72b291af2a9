// cell_geometry.hpp: operations on the deforming periodic cell (physics.md 3):
// construction, advance with the flow, Kraynik-Reinelt remap, wrapping, minimum image.
// Shared by every system that needs pair vectors (neighbours, geometry, observers).
#pragma once

#include "components/cell.hpp"
#include "components/flow.hpp"

#include <Eigen/Dense>

namespace model {

// Kraynik-Reinelt magic angle and period strain (physics.md 3.3).
inline constexpr double kr_magic_angle = 0.55357435889704525151;   // arctan((sqrt5-1)/2)
inline constexpr double kr_period_strain = 0.96242365011920689500;  // ln((3+sqrt5)/2)

// An undeformed cell with edges lx, ly, lz.  Kraynik-Reinelt requires lx == ly (square flow
// plane) and tilts the lattice by +theta*; a mixed cell (0 <= beta3 < 1) requires
// lx / ly = mixed_aspect(beta3) and turns that rectangle into the period-start lattice of
// physics.md 3.4; throws model::Error otherwise.
components::Cell make_cell(components::CellKind kind, double lx, double ly, double lz, double beta3 = 0);

// sqrt(1 - beta3^2): the in-plane eigenvalues of a mixed flow's gradient are +-kappa eps_dot.
double mixed_kappa(double beta3);

// Lx/Ly of the rectangle a mixed cell starts from (1 at beta3 = 0, 0.545 at 0.5, 0.207 at 0.9).
double mixed_aspect(double beta3);

// The strain eps_dot t of one lattice period: eps_p for KR, eps_p / kappa for a mixed cell.
double period_strain(const components::Cell& cell);

// Recomputes a mixed cell's period-start lattice and reduced basis from its stored fields
// (after reading a checkpoint); other cells have none.
void refresh_derived(components::Cell& cell);

// The affine stretch that carries the lattice of `build` onto that of `now` (KR or mixed, the
// same cell at two moments, remaps between them counted as whole periods).
Eigen::Matrix3d stretch_between(const components::Cell& build, const components::Cell& now);

// Advance the cell by a strain step: Lees-Edwards shift += shear_rate * ly * dt (mod lx);
// Kraynik-Reinelt eps += eps_dot * dt, snapped to the period strain within 1e-12.
void advance_cell(components::Cell& cell, const components::Flow& flow, double dt);

// True when a Kraynik-Reinelt or mixed cell has reached its period strain and must be remapped.
bool remap_due(const components::Cell& cell);

// Kraynik-Reinelt or mixed remap: eps <- 0, basis back to the period's start (same lattice).
void remap_cell(components::Cell& cell);

// Strain step (in units of 1/gamma_dot_ref) left before the next KR remap; +inf for LE.
double strain_to_remap(const components::Cell& cell, const components::Flow& flow);

// Wrap a position into the primary cell (LE: rectangle; KR: parallelogram prism).
Eigen::Vector3d wrap(const components::Cell& cell, const Eigen::Vector3d& x);

// Map a position given in the undeformed rectangular cell (lx x ly x lz, the configuration
// file's frame) onto the cell's lattice through fractional coordinates.
Eigen::Vector3d from_reference_frame(const components::Cell& cell, const Eigen::Vector3d& x);

struct MinimumImage {
    Eigen::Vector3d r;      // shortest image of d
    Eigen::Vector3d shift;  // lattice vector s with r = d + s
};

// Minimum image of d = x_j - x_i (exact while the range is below half the cell).
MinimumImage minimum_image(const components::Cell& cell, const Eigen::Vector3d& d);

// Lattice coordinates f with x = basis * f.
inline Eigen::Vector3d fractional(const components::Cell& cell, const Eigen::Vector3d& x)
{
    return cell.basis_inverse * x;
}

// A Gauss-reduced basis of the in-plane lattice of `basis` (|u| <= |v|, |u.v| <= |u|^2 / 2,
// the third vector unchanged), for which rounding fractional coordinates and testing the nine
// neighbours finds the minimum image, and whose bins stay as fat as the lattice allows.
Eigen::Matrix3d gauss_reduced_basis(const Eigen::Matrix3d& basis);

// The shortest non-zero in-plane lattice vector length of the current cell (for range checks).
double shortest_lattice_vector(const components::Cell& cell);

}  // namespace model
