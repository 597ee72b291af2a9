// flow_setup.hpp: build the imposed flow of physics.md 2 in hydrodynamic units
// (gamma_dot_ref = 2 eps_dot = 1) and recover (eps_dot, beta3, d1, d2, d3) from any L.
#pragma once

#include "components/flow.hpp"

#include <Eigen/Core>

namespace model {

// L = eps_dot [d1 d1 - d2 d2 + beta3 (d1 d2 - d2 d1)] with d3 = d1 x d2.
components::Flow make_planar_flow(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2,
                                  double eps_dot, double beta3);

// Simple shear u_x = y (beta3 = 1) and planar extension along x (beta3 = 0), eps_dot = 1/2.
components::Flow make_shear_flow();
components::Flow make_extension_flow();

// A mixed planar flow, 0 <= beta3 < 1, in the extension's frame (d1 = x, d2 = y), eps_dot = 1/2:
// L = eps_dot [[1, beta3], [-beta3, -1]] in the flow plane; beta3 = 0 is the extension.
components::Flow make_mixed_flow(double beta3);

// The flow's frame (d1, d2, d3, beta3, which the projections of physics.md 10 and the
// microstructure use) with no motion: rest, a Brownian suspension at Pe = 0 (physics.md 16).
components::Flow at_rest(components::Flow flow);

// The eigenframe decomposition of a planar velocity gradient (physics.md 2 sign rules).
components::Flow decompose_flow(const Eigen::Matrix3d& grad_u);

}  // namespace model
