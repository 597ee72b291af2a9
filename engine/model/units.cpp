#include "engine/model/units.hpp"

#include <cmath>

namespace model {

components::ResponseFunctions response_functions(const Eigen::Matrix3d& s,
                                                 const components::Flow& flow)
{
    const Eigen::Vector3d& d1 = flow.d1;
    const Eigen::Vector3d& d2 = flow.d2;
    const Eigen::Vector3d& d3 = flow.d3;
    const Eigen::Matrix3d dhat = d1 * d1.transpose() - d2 * d2.transpose();
    const Eigen::Matrix3d ehat =
        -0.5 * (d1 * d1.transpose() + d2 * d2.transpose()) + d3 * d3.transpose();
    const Eigen::Matrix3d g3hat = d1 * d2.transpose() + d2 * d1.transpose();
    components::ResponseFunctions r;
    r.kappa = (s.array() * dhat.array()).sum() / 2.0;
    r.lambda0 = 2.0 * (s.array() * ehat.array()).sum() / 3.0;
    r.lambda3 = (s.array() * g3hat.array()).sum() / 2.0;
    r.pressure = -s.trace() / 3.0;
    r.angle = 0.5 * std::atan2(r.lambda3, r.kappa);
    r.sigma_d1d3 = d1.dot(s * d3);
    r.sigma_d2d3 = d2.dot(s * d3);
    return r;
}

}  // namespace model
