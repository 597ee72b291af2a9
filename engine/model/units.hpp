// units.hpp: the one place where internal hydrodynamic units meet reported units
// (physics.md 1 and 10).  Internal: a = 1, 6 pi eta0 = 1, gamma_dot_ref = 2 eps_dot = 1,
// stress in F_H / a^2.  Reported: stress in eta0 eps_dot or F_R(0)/a^2, response functions in eta0.
#pragma once

#include "components/flow.hpp"
#include "components/stress.hpp"

#include <Eigen/Core>

namespace model {

inline constexpr double pi = 3.14159265358979323846;

// sigma / (eta0 eps_dot) = 12 pi sigma_tilde (eps_dot = 1/2 internally).
inline Eigen::Matrix3d stress_in_eta0_epsdot(const Eigen::Matrix3d& sigma_tilde)
{
    return 12.0 * pi * sigma_tilde;
}

// sigma a^2 / F_R(0) = (eps_dot / eps_dot0) sigma_tilde.
inline Eigen::Matrix3d stress_in_repulsive_units(const Eigen::Matrix3d& sigma_tilde, double rate)
{
    return rate * sigma_tilde;
}

// eps_dot kappa in F_R(0)/a^2 for kappa in eta0 at `rate` = eps_dot/eps_dot0: the quantity stress
// control holds (physics.md 8.7); eps_dot0 = F_R(0)/(12 pi eta0 a^2).
inline double dissipative_stress(double kappa, double rate)
{
    return rate * kappa / (12.0 * pi);
}

// The rate whose F_H is the solve's force unit: the run's rate, or at rest (a Brownian scene at
// Pe = 0, physics.md 16) that of Pe = 1, where F_H = kT / a and the clock counts time in
// 6 pi eta0 a^3 / kT.
inline double unit_rate(double rate)
{
    return rate > 0 ? rate : 1.0;
}

// Projections of physics.md 10 for a stress given in units of eta0 eps_dot (so kappa,
// lambda0, lambda3 come out in eta0 and p in eta0 eps_dot); angle in radians.
components::ResponseFunctions response_functions(const Eigen::Matrix3d& sigma_over_eta0_epsdot,
                                                 const components::Flow& flow);

// Classical functions from the response functions (physics.md 10), in eta0 (eta) and
// eta0 eps_dot (N1, N2).
struct ShearFunctions { double viscosity, n1, n2; };
inline ShearFunctions shear_functions(const components::ResponseFunctions& r)
{
    return {r.kappa / 2.0, -2.0 * r.lambda3, r.lambda3 - 1.5 * r.lambda0};
}
inline double extensional_viscosity(const components::ResponseFunctions& r) { return 2.0 * r.kappa; }
inline double trouton_ratio(double kappa_extension, double kappa_shear)
{
    return 4.0 * kappa_extension / kappa_shear;
}

// The rate a stress-controlled run starts from: where a suspension of kappa = 50 eta0 (typical
// below thickening at phi 0.50-0.56) carries the target, eps_dot kappa = stress.  It sets only the
// stiffness rule's starting value; the first solve sets the rate that meets the target.
inline double stress_start_rate(double stress)
{
    // eps_dot kappa = stress with eps_dot in eps_dot0 = F_R(0)/(12 pi eta0 a^2): rate = 12 pi stress / kappa.
    constexpr double kappa = 50.0;
    return 12.0 * pi * stress / kappa;
}

}  // namespace model
