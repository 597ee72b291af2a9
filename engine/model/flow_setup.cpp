#include "engine/model/flow_setup.hpp"

#include "engine/model/error.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace model {

components::Flow make_planar_flow(const Eigen::Vector3d& d1, const Eigen::Vector3d& d2,
                                  double eps_dot, double beta3)
{
    components::Flow f;
    f.d1 = d1.normalized();
    f.d2 = d2.normalized();
    f.d3 = f.d1.cross(f.d2);
    f.eps_dot = eps_dot;
    f.beta3 = beta3;
    f.grad_u = eps_dot * (f.d1 * f.d1.transpose() - f.d2 * f.d2.transpose() +
                          beta3 * (f.d1 * f.d2.transpose() - f.d2 * f.d1.transpose()));
    f.strain_rate = 0.5 * (f.grad_u + f.grad_u.transpose());
    const Eigen::Matrix3d w = 0.5 * (f.grad_u - f.grad_u.transpose());
    // W x = Omega x x  =>  Omega = (W_zy, W_xz, W_yx).
    f.omega_inf = Eigen::Vector3d(w(2, 1), w(0, 2), w(1, 0));
    return f;
}

components::Flow make_shear_flow()
{
    const double s = std::sqrt(0.5);
    return make_planar_flow(Eigen::Vector3d(s, s, 0), Eigen::Vector3d(-s, s, 0), 0.5, 1.0);
}

components::Flow make_extension_flow()
{
    return make_planar_flow(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0.5, 0.0);
}

components::Flow make_mixed_flow(double beta3)
{
    return make_planar_flow(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0.5, beta3);
}

components::Flow at_rest(components::Flow flow)
{
    flow.grad_u.setZero();
    flow.strain_rate.setZero();
    flow.omega_inf.setZero();
    flow.eps_dot = 0;
    return flow;
}

components::Flow decompose_flow(const Eigen::Matrix3d& grad_u)
{
    const Eigen::Matrix3d d = 0.5 * (grad_u + grad_u.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d);
    const double eps_dot = eig.eigenvalues()(2);
    if (!(eps_dot > 0)) throw Error("decompose_flow: the strain rate has no positive eigenvalue");
    Eigen::Vector3d d1 = eig.eigenvectors().col(2);
    Eigen::Vector3d d2 = eig.eigenvectors().col(0);
    double beta3 = d1.dot(grad_u * d2) / eps_dot;
    // beta3 = 0 up to round-off: choose d2 so that d3 = +z (physics.md 2); else beta3 >= 0.
    const bool pure_extension = std::abs(beta3) < 1e-12;
    if (pure_extension ? d1.cross(d2).z() < 0 : beta3 < 0) d2 = -d2;
    beta3 = pure_extension ? 0.0 : d1.dot(grad_u * d2) / eps_dot;
    components::Flow f = make_planar_flow(d1, d2, eps_dot, beta3);
    f.grad_u = grad_u;
    f.strain_rate = d;
    return f;
}

}  // namespace model
