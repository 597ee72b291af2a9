#include "engine/cell_geometry.hpp"

#include "engine/error.hpp"

#include <Eigen/LU>  // Matrix3d::inverse and determinant are defined in the LU module

#include <cmath>
#include <limits>
#include <string>

namespace engine {

using components::Cell;
using components::CellKind;

namespace {

void set_basis(Cell& cell, const Eigen::Matrix3d& basis)
{
    cell.basis = basis;
    cell.basis_inverse = basis.inverse();
}

Eigen::Matrix3d kr_basis(const Cell& cell, double eps)
{
    const double c = std::cos(kr_magic_angle), s = std::sin(kr_magic_angle);
    const double l = cell.lx;
    Eigen::Matrix3d b;
    b << l * c, -l * s, 0,
         l * s, l * c, 0,
         0, 0, cell.lz;
    Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
    h(0, 0) = std::exp(eps);
    h(1, 1) = std::exp(-eps);
    return h * b;
}

Eigen::Matrix3d le_basis(const Cell& cell)
{
    Eigen::Matrix3d b;
    b << cell.lx, cell.shift, 0,
         0, cell.ly, 0,
         0, 0, cell.lz;
    return b;
}

}  // namespace

Cell make_cell(CellKind kind, double lx, double ly, double lz)
{
    if (!(lx > 0 && ly > 0 && lz > 0))
        throw Error("cell edges must be positive, got " + std::to_string(lx) + " " +
                    std::to_string(ly) + " " + std::to_string(lz));
    Cell cell;
    cell.kind = kind;
    cell.lx = lx;
    cell.ly = ly;
    cell.lz = lz;
    if (kind == CellKind::kraynik_reinelt) {
        if (std::abs(lx - ly) > 1e-9 * lx)
            throw Error("planar extension (Kraynik-Reinelt) needs a square flow plane, Lx = Ly; got Lx = " +
                        std::to_string(lx) + ", Ly = " + std::to_string(ly));
        cell.ly = lx;
        set_basis(cell, kr_basis(cell, 0.0));
    } else {
        set_basis(cell, le_basis(cell));
    }
    return cell;
}

void advance_cell(Cell& cell, const components::Flow& flow, double dt)
{
    if (cell.kind == CellKind::lees_edwards) {
        const double shear_rate = flow.grad_u(0, 1);
        cell.shift = std::fmod(cell.shift + shear_rate * cell.ly * dt, cell.lx);
        if (cell.shift < 0) cell.shift += cell.lx;
        // A tiny negative remainder plus lx rounds to lx itself, outside [0, lx).
        if (cell.shift >= cell.lx) cell.shift -= cell.lx;
        set_basis(cell, le_basis(cell));
        return;
    }
    cell.eps_since_remap += flow.eps_dot * dt;
    if (std::abs(cell.eps_since_remap - kr_period_strain) < 1e-12)
        cell.eps_since_remap = kr_period_strain;
    set_basis(cell, kr_basis(cell, cell.eps_since_remap));
}

bool remap_due(const Cell& cell)
{
    return cell.kind == CellKind::kraynik_reinelt && cell.eps_since_remap >= kr_period_strain;
}

void remap_cell(Cell& cell)
{
    cell.eps_since_remap = 0.0;
    cell.remaps += 1;
    set_basis(cell, kr_basis(cell, 0.0));
}

double strain_to_remap(const Cell& cell, const components::Flow& flow)
{
    if (cell.kind != CellKind::kraynik_reinelt || flow.eps_dot <= 0)
        return std::numeric_limits<double>::infinity();
    return (kr_period_strain - cell.eps_since_remap) / flow.eps_dot;
}

Eigen::Vector3d wrap(const Cell& cell, const Eigen::Vector3d& x)
{
    if (cell.kind == CellKind::lees_edwards) {
        Eigen::Vector3d w = x;
        const double k = std::floor(w.y() / cell.ly);
        w.y() -= k * cell.ly;
        w.x() -= k * cell.shift;
        w.x() -= cell.lx * std::floor(w.x() / cell.lx);
        w.z() -= cell.lz * std::floor(w.z() / cell.lz);
        // Round-off can leave a coordinate equal to the upper edge.
        if (w.x() >= cell.lx) w.x() -= cell.lx;
        if (w.y() >= cell.ly) w.y() -= cell.ly;
        if (w.z() >= cell.lz) w.z() -= cell.lz;
        return w;
    }
    Eigen::Vector3d f = cell.basis_inverse * x;
    for (int k = 0; k < 3; ++k) {
        f[k] -= std::floor(f[k]);
        if (f[k] >= 1.0) f[k] -= 1.0;
    }
    return cell.basis * f;
}

Eigen::Vector3d from_reference_frame(const Cell& cell, const Eigen::Vector3d& x)
{
    const Eigen::Vector3d f(x.x() / cell.lx, x.y() / cell.ly, x.z() / cell.lz);
    return cell.basis * f;
}

MinimumImage minimum_image(const Cell& cell, const Eigen::Vector3d& d)
{
    if (cell.kind == CellKind::lees_edwards) {
        Eigen::Vector3d r = d;
        const double k = std::round(r.y() / cell.ly);
        r.y() -= k * cell.ly;
        r.x() -= k * cell.shift;
        r.x() -= cell.lx * std::round(r.x() / cell.lx);
        r.z() -= cell.lz * std::round(r.z() / cell.lz);
        return {r, r - d};
    }
    Eigen::Vector3d f = cell.basis_inverse * d;
    for (int k = 0; k < 3; ++k) f[k] -= std::round(f[k]);
    const Eigen::Vector3d base = cell.basis * f;
    const Eigen::Vector3d l1 = cell.basis.col(0), l2 = cell.basis.col(1);
    Eigen::Vector3d best = base;
    double best_sq = base.squaredNorm();
    for (int m1 = -1; m1 <= 1; ++m1)
        for (int m2 = -1; m2 <= 1; ++m2) {
            if (m1 == 0 && m2 == 0) continue;
            const Eigen::Vector3d c = base + m1 * l1 + m2 * l2;
            const double sq = c.squaredNorm();
            if (sq < best_sq) {
                best_sq = sq;
                best = c;
            }
        }
    return {best, best - d};
}

double shortest_lattice_vector(const Cell& cell)
{
    const Eigen::Vector3d l1 = cell.basis.col(0), l2 = cell.basis.col(1);
    double best = std::numeric_limits<double>::infinity();
    for (int m1 = -3; m1 <= 3; ++m1)
        for (int m2 = -3; m2 <= 3; ++m2) {
            if (m1 == 0 && m2 == 0) continue;
            best = std::min(best, (m1 * l1 + m2 * l2).norm());
        }
    return std::min(best, cell.lz);
}

}  // namespace engine
