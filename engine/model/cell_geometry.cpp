#include "engine/model/cell_geometry.hpp"

#include "engine/model/error.hpp"

#include <Eigen/LU>  // Matrix3d::inverse and determinant are defined in the LU module

#include <cmath>
#include <limits>
#include <string>

namespace model {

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

// Mixed flows (physics.md 3.4): in units of eps_dot the in-plane velocity gradient is
// A = [[1, beta3], [-beta3, -1]], with eigenvalues +-kappa; the stretch since a period's start
// is exp(A eps) = cosh(kappa eps) I + sinh(kappa eps)/kappa A (A^2 = kappa^2 I).
Eigen::Matrix3d mixed_stretch(double beta3, double eps)
{
    if (beta3 == 0) {   // the Kraynik-Reinelt stretch, computed as that cell computes it (bitwise the same run)
        Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
        h(0, 0) = std::exp(eps);
        h(1, 1) = std::exp(-eps);
        return h;
    }
    const double k = mixed_kappa(beta3);
    const double c = std::cosh(k * eps), sk = std::sinh(k * eps) / k;
    Eigen::Matrix3d e = Eigen::Matrix3d::Identity();
    e(0, 0) = c + sk;
    e(0, 1) = sk * beta3;
    e(1, 0) = -sk * beta3;
    e(1, 1) = c - sk;
    return e;
}

// The period-start lattice of unit area, B0 = V diag(r, 1/r) R(theta*) / sqrt(kappa): V's unit
// columns are A's eigenvectors (det V = kappa), R(theta*) the Kraynik-Reinelt tilt, so
// B0^-1 exp(A eps_p / kappa) B0 = R^T diag(e^eps_p, e^-eps_p) R = M, the KR matrix, for any r;
// r^2 = (sqrt(beta3^2 + 4) - beta3) / 2 makes the two columns orthogonal (physics.md 3.4), so the
// lattice starts as a rotated rectangle and a configuration of that rectangle maps undistorted.
Eigen::Matrix2d mixed_unit_basis0(double beta3)
{
    const double k = mixed_kappa(beta3), n = std::sqrt(2.0 * (1.0 + k));
    const double r = std::sqrt(0.5 * (std::sqrt(beta3 * beta3 + 4.0) - beta3)), d = 1.0 / std::sqrt(k);
    Eigen::Matrix2d v;
    v << (1 + k) / n, -beta3 / n,
         -beta3 / n, (1 + k) / n;
    const double c = std::cos(kr_magic_angle), s = std::sin(kr_magic_angle);
    Eigen::Matrix2d tilt;
    tilt << c, -s,
            s, c;
    return v * Eigen::Vector2d(d * r, d / r).asDiagonal() * tilt;
}

Eigen::Matrix3d mixed_basis0(const Cell& cell)
{
    Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
    const double side = cell.lx == cell.ly ? cell.lx : std::sqrt(cell.lx * cell.ly);
    b.topLeftCorner<2, 2>() = side * mixed_unit_basis0(cell.beta3);
    b(2, 2) = cell.lz;
    return b;
}

void reduce_in_plane(Cell& cell)
{
    cell.reduced = gauss_reduced_basis(cell.basis);
    cell.reduced_inverse = cell.reduced.inverse();
}

void set_mixed_basis(Cell& cell, double eps)
{
    set_basis(cell, mixed_stretch(cell.beta3, eps) * cell.basis0);
    reduce_in_plane(cell);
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

Eigen::Matrix3d gauss_reduced_basis(const Eigen::Matrix3d& basis)
{
    Eigen::Vector3d u = basis.col(0), v = basis.col(1);
    if (v.squaredNorm() < u.squaredNorm()) std::swap(u, v);
    for (int iteration = 0; iteration < 200; ++iteration) {
        v -= std::round(u.dot(v) / u.squaredNorm()) * u;
        if (v.squaredNorm() >= u.squaredNorm()) break;
        std::swap(u, v);
    }
    Eigen::Matrix3d reduced;
    reduced.col(0) = u;
    reduced.col(1) = v;
    reduced.col(2) = basis.col(2);
    return reduced;
}

double mixed_kappa(double beta3) { return std::sqrt((1.0 - beta3) * (1.0 + beta3)); }

double mixed_aspect(double beta3)
{
    const Eigen::Matrix2d b = mixed_unit_basis0(beta3);
    return b.col(0).norm() / b.col(1).norm();
}

double period_strain(const Cell& cell)
{
    return cell.kind == CellKind::mixed ? kr_period_strain / mixed_kappa(cell.beta3) : kr_period_strain;
}

Cell make_cell(CellKind kind, double lx, double ly, double lz, double beta3)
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
    } else if (kind == CellKind::mixed) {
        if (!(beta3 >= 0 && beta3 < 1))
            throw Error("a mixed flow needs 0 <= beta3 < 1; got " + std::to_string(beta3));
        const double aspect = mixed_aspect(beta3);
        if (std::abs(lx / ly - aspect) > 1e-9 * aspect)
            throw Error("a mixed flow at beta3 = " + std::to_string(beta3) + " needs a flow plane with Lx/Ly = " +
                        std::to_string(aspect) + " (physics.md 3.4); got Lx = " + std::to_string(lx) +
                        ", Ly = " + std::to_string(ly));
        cell.beta3 = beta3;
        cell.basis0 = mixed_basis0(cell);
        set_mixed_basis(cell, 0.0);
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
    const double period = period_strain(cell);
    cell.eps_since_remap += flow.eps_dot * dt;
    if (std::abs(cell.eps_since_remap - period) < 1e-12) cell.eps_since_remap = period;
    if (cell.kind == CellKind::mixed)
        set_mixed_basis(cell, cell.eps_since_remap);
    else
        set_basis(cell, kr_basis(cell, cell.eps_since_remap));
}

bool remap_due(const Cell& cell)
{
    return cell.kind != CellKind::lees_edwards && cell.eps_since_remap >= period_strain(cell);
}

void remap_cell(Cell& cell)
{
    cell.eps_since_remap = 0.0;
    cell.remaps += 1;
    if (cell.kind == CellKind::mixed)
        set_mixed_basis(cell, 0.0);
    else
        set_basis(cell, kr_basis(cell, 0.0));
}

void refresh_derived(Cell& cell)
{
    if (cell.kind != CellKind::mixed) return;
    cell.basis0 = mixed_basis0(cell);
    reduce_in_plane(cell);
}

Eigen::Matrix3d stretch_between(const Cell& build, const Cell& now)
{
    const double eps = now.eps_since_remap - build.eps_since_remap +
                       static_cast<double>(now.remaps - build.remaps) * period_strain(now);
    if (now.kind == CellKind::mixed) return mixed_stretch(now.beta3, eps);
    Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
    f(0, 0) = std::exp(eps);
    f(1, 1) = std::exp(-eps);
    return f;
}

double strain_to_remap(const Cell& cell, const components::Flow& flow)
{
    if (cell.kind == CellKind::lees_edwards || flow.eps_dot <= 0) return std::numeric_limits<double>::infinity();
    return (period_strain(cell) - cell.eps_since_remap) / flow.eps_dot;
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
    // A mixed cell can be far from reduced; its reduced basis spans the same lattice.  At
    // beta3 = 0 it is the Kraynik-Reinelt cell, reduced over its whole period (physics.md 3.3).
    const bool mixed = cell.kind == CellKind::mixed && cell.beta3 != 0;
    const Eigen::Matrix3d& basis = mixed ? cell.reduced : cell.basis;
    Eigen::Vector3d f = (mixed ? cell.reduced_inverse : cell.basis_inverse) * d;
    for (int k = 0; k < 3; ++k) f[k] -= std::round(f[k]);
    const Eigen::Vector3d base = basis * f;
    const Eigen::Vector3d l1 = basis.col(0), l2 = basis.col(1);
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
    const Eigen::Matrix3d& basis = cell.kind == CellKind::mixed && cell.beta3 != 0 ? cell.reduced : cell.basis;
    const Eigen::Vector3d l1 = basis.col(0), l2 = basis.col(1);
    double best = std::numeric_limits<double>::infinity();
    for (int m1 = -3; m1 <= 3; ++m1)
        for (int m2 = -3; m2 <= 3; ++m2) {
            if (m1 == 0 && m2 == 0) continue;
            best = std::min(best, (m1 * l1 + m2 * l2).norm());
        }
    return std::min(best, cell.lz);
}

}  // namespace model
