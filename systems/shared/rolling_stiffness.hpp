// rolling_stiffness.hpp: the rolling and twisting springs' kinematics and linearised stiffness
// (physics.md 5.8, 8.5).  For the pair's angular velocities the springs advance at
//   Br v = l (Omega_j - Omega_i) x n        (rolling, in the tangent plane)
//   Bw v = l n . (Omega_j - Omega_i)        (twisting)
// and their torques -Br^T f_r, -Bw^T f_w change at the rate -K v with K = kr_e Br^T Br + kw_e Bw^T Bw
// acting on the rotations only: K^{ii} = K^{jj} = -K^{ij} = kr_e Q + kw_e n n^T, with
// kr_e = kr abar l^2 and kw_e = kw abar l^2 (0 for a spring held at its limit).  Shared by the
// rolling update, the rolling resistance (torques and K (V_aff - V_ref)) and the solve (R + c K).
#pragma once

#include "engine/model/resistance_functions.hpp"

namespace systems::rolling_stiffness {

using model::resistance::Mat3;
using model::resistance::Vec3;
using Vec6 = Eigen::Matrix<double, 6, 1>;

inline Vec3 rolling_velocity(double arm, const Vec3& n, const Vec3& omega_i, const Vec3& omega_j)
{
    return arm * (omega_j - omega_i).cross(n);
}

inline double twisting_velocity(double arm, const Vec3& n, const Vec3& omega_i, const Vec3& omega_j)
{
    return arm * n.dot(omega_j - omega_i);
}

// The torques (T_i, T_j) of rolling force f_r (tangent) and twisting force f_w through arm l.
inline Vec6 torques(double arm, const Vec3& n, const Vec3& f_r, double f_w)
{
    const Vec3 ti = arm * (n.cross(f_r) + f_w * n);
    Vec6 out;
    out << ti, -ti;
    return out;
}

// The rotation-rotation block of K for ab = ii, jj (+) or ij (-).
inline Mat3 block(double kr_e, double kw_e, const Vec3& n, int ab)
{
    const Mat3 p = n * n.transpose();
    const Mat3 k = kr_e * (Mat3::Identity() - p) + kw_e * p;
    return ab == model::resistance::ij ? Mat3(-k) : k;
}

// K v on the rotations without forming K: (K^{ii} Omega_i + K^{ij} Omega_j, K^{ji} Omega_i + K^{jj} Omega_j).
inline Vec6 apply(double kr_e, double kw_e, const Vec3& n, const Vec3& omega_i, const Vec3& omega_j)
{
    const Vec3 d = omega_i - omega_j;
    const double along = n.dot(d);
    const Vec3 kd = kr_e * (d - along * n) + kw_e * along * n;
    Vec6 out;
    out << kd, -kd;
    return out;
}

}  // namespace systems::rolling_stiffness
