// contact_stiffness.hpp: the linearised stiffness of a contact's springs (physics.md 8.5).
// For the pair's generalised velocity v = (U_i, Omega_i, U_j, Omega_j) the normal spring force
// changes at the rate -kn_e Bn^T Bn v and the tangential one at -kt_e Bt^T Bt v, with
//   Bn v = n . (U_j - U_i)                                   (approach rate, times -1)
//   Bt v = Q (U_j - U_i) + n x (a_i Omega_i + a_j Omega_j)   (slip velocity, physics.md 5.2)
// kn_e = kn abar, kt_e = kt abar (zero for a sliding or frictionless contact).  Inside a stick-slip
// iteration a sliding contact has a sliding direction t (a unit vector in the tangent plane, zero
// otherwise): its force at the cone's edge turns with the slip but keeps its size, so its
// stiffness acts across t only, kt_e (Q - t t^T) in place of kt_e Q, with kt_e the edge force over
// the trial spring's length.  K is symmetric positive semi-definite and annihilates a uniform
// translation.  Shared by contacts (the load K (V_aff - V_ref)), solve (R + c K) and stress (the
// force the solve used).
#pragma once

#include "engine/model/resistance_functions.hpp"

namespace systems::stiffness {

using model::resistance::Block6;
using model::resistance::Mat3;
using model::resistance::Vec3;
using Vec12 = Eigen::Matrix<double, 12, 1>;

inline Block6 block(double kn_e, double kt_e, double ai, double aj, const Vec3& n, int ab);

// K^{ab} for ab = ii, ij or jj (model::resistance::ii, ij, jj); K^{ji} = (K^{ij})^T.
// With a sliding direction t, the tangential projector Q - t t^T replaces Q (blocks from
// Bt^T (Q - t t^T) Bt, Bt = (-Q, a_i [n]x, Q, a_j [n]x)).  A zero t (no direction) gives the
// block without one bit for bit, so a contact's block depends on its own state alone.
inline Block6 block(double kn_e, double kt_e, double ai, double aj, const Vec3& n, int ab, const Vec3& t)
{
    if (t.isZero(0)) return block(kn_e, kt_e, ai, aj, n, ab);
    const Mat3 p = n * n.transpose();
    const Mat3 q = Mat3::Identity() - p - t * t.transpose();
    const Mat3 nx = model::resistance::cross_matrix(n);
    const Mat3 qn = q * nx, nq = nx * q, nqn = nx * q * nx;
    Block6 k;
    if (ab == model::resistance::ii) {
        k.topLeftCorner<3, 3>() = kn_e * p + kt_e * q;
        k.topRightCorner<3, 3>() = -kt_e * ai * qn;
        k.bottomLeftCorner<3, 3>() = kt_e * ai * nq;
        k.bottomRightCorner<3, 3>() = -kt_e * ai * ai * nqn;
    } else if (ab == model::resistance::jj) {
        k.topLeftCorner<3, 3>() = kn_e * p + kt_e * q;
        k.topRightCorner<3, 3>() = kt_e * aj * qn;
        k.bottomLeftCorner<3, 3>() = -kt_e * aj * nq;
        k.bottomRightCorner<3, 3>() = -kt_e * aj * aj * nqn;
    } else {
        k.topLeftCorner<3, 3>() = -kn_e * p - kt_e * q;
        k.topRightCorner<3, 3>() = -kt_e * aj * qn;
        k.bottomLeftCorner<3, 3>() = -kt_e * ai * nq;
        k.bottomRightCorner<3, 3>() = -kt_e * ai * aj * nqn;
    }
    return k;
}

inline Block6 block(double kn_e, double kt_e, double ai, double aj, const Vec3& n, int ab)
{
    const Mat3 p = n * n.transpose();
    const Mat3 q = Mat3::Identity() - p;
    const Mat3 nx = model::resistance::cross_matrix(n);
    Block6 k;
    if (ab == model::resistance::ii) {
        k.topLeftCorner<3, 3>() = kn_e * p + kt_e * q;
        k.topRightCorner<3, 3>() = -kt_e * ai * nx;
        k.bottomLeftCorner<3, 3>() = kt_e * ai * nx;
        k.bottomRightCorner<3, 3>() = kt_e * ai * ai * q;
    } else if (ab == model::resistance::jj) {
        k.topLeftCorner<3, 3>() = kn_e * p + kt_e * q;
        k.topRightCorner<3, 3>() = kt_e * aj * nx;
        k.bottomLeftCorner<3, 3>() = -kt_e * aj * nx;
        k.bottomRightCorner<3, 3>() = kt_e * aj * aj * q;
    } else {   // rows of i, columns of j
        k.topLeftCorner<3, 3>() = -kn_e * p - kt_e * q;
        k.topRightCorner<3, 3>() = -kt_e * aj * nx;
        k.bottomLeftCorner<3, 3>() = -kt_e * ai * nx;
        k.bottomRightCorner<3, 3>() = kt_e * ai * aj * q;
    }
    return k;
}

// K v without forming K (t: the sliding direction, zero when none).
inline Vec12 apply(double kn_e, double kt_e, double ai, double aj, const Vec3& n, const Vec12& v,
                   const Vec3& t = Vec3::Zero())
{
    const Vec3 du = v.segment<3>(6) - v.segment<3>(0);
    const double approach = n.dot(du);
    const Vec3 slip = du - approach * n + n.cross(ai * v.segment<3>(3) + aj * v.segment<3>(9));
    const Vec3 fn = kn_e * approach * n, ft = kt_e * (slip - t.dot(slip) * t);
    Vec12 out;
    out.segment<3>(0) = -fn - ft;
    out.segment<3>(3) = -ai * n.cross(ft);
    out.segment<3>(6) = fn + ft;
    out.segment<3>(9) = -aj * n.cross(ft);
    return out;
}

}  // namespace systems::stiffness
