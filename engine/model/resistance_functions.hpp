// resistance_functions.hpp: leading-order two-sphere resistance functions and pair
// coefficients (physics.md 4.3-4.4), the 6x6 pair blocks (4.5), strain forces (4.6) and the
// stresslet (4.7), in hydrodynamic units (6 pi eta0 = a = 1).  Shared by lubrication,
// contacts (dashpots) and stress so that every system uses one formula.
// Index of the four scalars of a family: 0 = ii, 1 = ij, 2 = ji, 3 = jj.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>

namespace model::resistance {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Block6 = Eigen::Matrix<double, 6, 6>;
using Family = std::array<double, 4>;

enum : int { ii = 0, ij = 1, ji = 2, jj = 3 };

// Coefficient functions of the size ratio beta = a_j / a_i (physics.md 4.3).
inline double g_xa(double b) { return 2 * b * b / std::pow(1 + b, 3); }
inline double g_ya(double b) { return 4 * b * (2 + b + 2 * b * b) / (15 * std::pow(1 + b, 3)); }
inline double g_yb(double b) { return -b * (4 + b) / (5 * (1 + b) * (1 + b)); }
inline double g_yc(double b) { return 2 * b / (5 * (1 + b)); }
inline double g_yc12(double b) { return 4 * b * b / (5 * std::pow(1 + b, 4)); }
inline double g_xg(double b) { return 3 * b * b / std::pow(1 + b, 3); }
inline double g_yg(double b) { return b * (4 - b + 7 * b * b) / (10 * std::pow(1 + b, 3)); }
inline double g_yh(double b) { return b * (2 - b) / (10 * (1 + b) * (1 + b)); }
inline double g_yh12(double b) { return b * b * (1 + 7 * b) / (20 * (1 + b) * (1 + b)); }
inline double g_xm(double b) { return 6 * b * b / (5 * std::pow(1 + b, 3)); }
inline double g_xm12(double b) { return 6 * b * b * b / (5 * std::pow(1 + b, 3)); }
inline double g_ym(double b) { return 6 * b * (1 - b + 4 * b * b) / (25 * std::pow(1 + b, 3)); }
inline double g_ym12(double b) { return 3 * b * b * (7 - 10 * b + 7 * b * b) / (50 * std::pow(1 + b, 3)); }

// The nine families of a pair, per unit zeta (X) or ell (Y), radii in units of a (4.4).
struct PairCoefficients {
    Family xa, ya, yb, yc, xg, yg, yh, xm, ym;
};

inline PairCoefficients compute_pair_coefficients(double ai, double aj)
{
    const double b = aj / ai, bp = ai / aj;
    const double ai2 = ai * ai, aj2 = aj * aj, ai3 = ai2 * ai, aj3 = aj2 * aj;
    PairCoefficients c;
    c.xa = {ai * g_xa(b), -ai * g_xa(b), -ai * g_xa(b), aj * g_xa(bp)};
    c.ya = {ai * g_ya(b), -ai * g_ya(b), -ai * g_ya(b), aj * g_ya(bp)};
    c.yb = {2. / 3 * ai2 * g_yb(b), -2. / 3 * ai2 * g_yb(b), 2. / 3 * aj2 * g_yb(bp), -2. / 3 * aj2 * g_yb(bp)};
    const double yc12 = std::pow(ai + aj, 3) / 6 * g_yc12(b);
    c.yc = {4. / 3 * ai3 * g_yc(b), yc12, yc12, 4. / 3 * aj3 * g_yc(bp)};
    c.xg = {2. / 3 * ai2 * g_xg(b), -2. / 3 * ai2 * g_xg(b), 2. / 3 * aj2 * g_xg(bp), -2. / 3 * aj2 * g_xg(bp)};
    c.yg = {2. / 3 * ai2 * g_yg(b), -2. / 3 * ai2 * g_yg(b), 2. / 3 * aj2 * g_yg(bp), -2. / 3 * aj2 * g_yg(bp)};
    c.yh = {4. / 3 * ai3 * g_yh(b), 4. / 3 * ai3 * g_yh12(b), 4. / 3 * aj3 * g_yh12(bp), 4. / 3 * aj3 * g_yh(bp)};
    const double xm12 = 10. / 9 * ai3 * g_xm12(b), ym12 = 10. / 9 * ai3 * g_ym12(b);
    c.xm = {10. / 9 * ai3 * g_xm(b), xm12, xm12, 10. / 9 * aj3 * g_xm(bp)};
    c.ym = {10. / 9 * ai3 * g_ym(b), ym12, ym12, 10. / 9 * aj3 * g_ym(bp)};
    return c;
}

// The families of a pair of radii, remembered per thread for the last few pairs of radii met:
// a suspension has one or two sizes, so nearly every call is a lookup instead of the ten pow()
// of compute_pair_coefficients, and each value is bitwise the one it computes.
inline PairCoefficients pair_coefficients(double ai, double aj)
{
    struct Entry {
        double ai = -1, aj = -1;
        PairCoefficients c;
    };
    constexpr int size = 4;   // the three pairs of two sizes, and one to spare
    thread_local std::array<Entry, size> cache;
    thread_local int next = 0;
    for (const Entry& e : cache)
        if (e.ai == ai && e.aj == aj) return e.c;
    Entry& e = cache[next];
    next = (next + 1) % size;
    e = {ai, aj, compute_pair_coefficients(ai, aj)};
    return e.c;
}

// Regularised gap functions of 4.2.
inline double gap_zeta(double h, double delta) { return 1.0 / (h + delta); }
inline double gap_ell(double h, double delta) { return h + delta < 1.0 ? std::log(1.0 / (h + delta)) : 0.0; }

// Cross-product matrix: cross_matrix(n) * v = n x v.
inline Mat3 cross_matrix(const Vec3& n)
{
    Mat3 m;
    m << 0, -n.z(), n.y(),
         n.z(), 0, -n.x(),
         -n.y(), n.x(), 0;
    return m;
}

// R^{ab} of 4.5 acting on (Delta U_b, Delta Omega_b); ab is one of ii, ij, jj (ji = ij^T).
inline Block6 pair_block(const PairCoefficients& c, int ab, const Vec3& n, double zeta, double ell)
{
    const int ba = ab == ij ? ji : (ab == ji ? ij : ab);
    const Mat3 p = n * n.transpose();
    const Mat3 q = Mat3::Identity() - p;
    const Mat3 nx = cross_matrix(n);
    Block6 r;
    r.topLeftCorner<3, 3>() = zeta * c.xa[ab] * p + ell * c.ya[ab] * q;
    r.topRightCorner<3, 3>() = ell * c.yb[ba] * nx;      // force on a from rotation of b
    r.bottomLeftCorner<3, 3>() = -ell * c.yb[ab] * nx;   // torque on a from translation of b
    r.bottomRightCorner<3, 3>() = ell * c.yc[ab] * q;
    return r;
}

// Forces and torques from the imposed strain (4.6): (F_i, T_i, F_j, T_j).
inline Eigen::Matrix<double, 12, 1> strain_load(const PairCoefficients& c, const Vec3& n,
                                                const Mat3& e, double zeta, double ell)
{
    const Vec3 en = e * n;
    const double nen = n.dot(en);
    const Vec3 tangential = en - nen * n;
    const Vec3 nxen = n.cross(en);
    Eigen::Matrix<double, 12, 1> f;
    f.segment<3>(0) = zeta * (c.xg[ii] + c.xg[ji]) * nen * n + 2 * ell * (c.yg[ii] + c.yg[ji]) * tangential;
    f.segment<3>(3) = 2 * ell * (c.yh[ii] + c.yh[ji]) * nxen;
    f.segment<3>(6) = zeta * (c.xg[ij] + c.xg[jj]) * nen * n + 2 * ell * (c.yg[ij] + c.yg[jj]) * tangential;
    f.segment<3>(9) = 2 * ell * (c.yh[ij] + c.yh[jj]) * nxen;
    return f;
}

inline Mat3 sym(const Vec3& a, const Vec3& b) { return 0.5 * (a * b.transpose() + b * a.transpose()); }

// Pair sum S_i + S_j of the velocity terms of 4.7 for non-affine velocities (dU_i, dO_i, dU_j, dO_j).
inline Mat3 stresslet_velocity(const PairCoefficients& c, const Vec3& n, double zeta, double ell,
                               const Vec3& du_i, const Vec3& do_i, const Vec3& du_j, const Vec3& do_j)
{
    const Mat3 p = n * n.transpose();
    Mat3 s = Mat3::Zero();
    // beta = i (columns ii and ji summed over alpha), beta = j (ij and jj).
    const double xg_i = c.xg[ii] + c.xg[ji], xg_j = c.xg[ij] + c.xg[jj];
    const double yg_i = c.yg[ii] + c.yg[ji], yg_j = c.yg[ij] + c.yg[jj];
    const double yh_i = c.yh[ii] + c.yh[ji], yh_j = c.yh[ij] + c.yh[jj];
    const double nu_i = n.dot(du_i), nu_j = n.dot(du_j);
    s -= zeta * (xg_i * nu_i + xg_j * nu_j) * p;
    s -= 2 * ell * (yg_i * (sym(n, du_i) - nu_i * p) + yg_j * (sym(n, du_j) - nu_j * p));
    s -= 2 * ell * (yh_i * sym(n, do_i.cross(n)) + yh_j * sym(n, do_j.cross(n)));
    return s;
}

// Pair sum S_i + S_j of the strain terms of 4.7.
inline Mat3 stresslet_strain(const PairCoefficients& c, const Vec3& n, const Mat3& e, double zeta, double ell)
{
    const Vec3 en = e * n;
    const double nen = n.dot(en);
    const Mat3 p = n * n.transpose();
    const double xm = c.xm[ii] + c.xm[ij] + c.xm[ji] + c.xm[jj];
    const double ym = c.ym[ii] + c.ym[ij] + c.ym[ji] + c.ym[jj];
    return 1.5 * zeta * xm * nen * p + 2 * ell * ym * (sym(n, en) - nen * p);
}

// Strain-strain dissipation E:M:E of a pair (4.7).
inline double strain_dissipation(const PairCoefficients& c, const Vec3& n, const Mat3& e, double zeta, double ell)
{
    const Vec3 en = e * n;
    const double nen = n.dot(en);
    const double xm = c.xm[ii] + c.xm[ij] + c.xm[ji] + c.xm[jj];
    const double ym = c.ym[ii] + c.ym[ij] + c.ym[ji] + c.ym[jj];
    return 1.5 * zeta * xm * nen * nen + 2 * ell * ym * (en.squaredNorm() - nen * nen);
}

}  // namespace model::resistance
