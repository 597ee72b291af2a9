#include "systems/rolling_resistance.hpp"

#include "systems/shared/pair_loop.hpp"
#include "systems/shared/rolling_stiffness.hpp"

namespace systems {

void RollingResistance::operator()(components::World& world) const
{
    using namespace rolling_stiffness;
    auto& rs = world.rolling;
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    const auto& start = world.integrator;
    const std::size_t n = pairs.size();
    const auto m = static_cast<Eigen::Index>(n);
    if (static_cast<std::size_t>(rs.torque.cols()) != n) rs.torque.setZero(6, m);
    if (implicit_springs && rs.stiffness_rolling.size() != n) {
        rs.stiffness_rolling.assign(n, 0.0);
        rs.stiffness_twisting.assign(n, 0.0);
        rs.stiffness_torque.setZero(6, m);
    }
    const model::RollingLaw& rl = law.rolling;
    for_each_pair(n, [&](std::size_t p) {
        const auto c = static_cast<Eigen::Index>(p);
        const bool contact = pairs.contact[p] && rs.size() == n;
        if (!contact) {
            rs.torque.col(c).setZero();
            if (implicit_springs) {
                rs.stiffness_rolling[p] = rs.stiffness_twisting[p] = 0;
                rs.stiffness_torque.col(c).setZero();
            }
            return;
        }
        const auto i = pairs.i[p], j = pairs.j[p];
        const double ai = radius[i], aj = radius[j];
        const double abar = 0.5 * (ai + aj), arm = model::rolling_arm(ai, aj);
        const Vec3 nrm = pairs.normal.col(c);
        rs.torque.col(c) = torques(arm, nrm, rl.kr * abar * rs.roll.col(c), rl.kw * abar * rs.twist[p]);
        if (!implicit_springs) return;
        const double kr_e = rl.rolling() && !rs.rolling_at_limit[p] ? rl.kr * abar * arm * arm : 0.0;
        const double kw_e = rl.twisting() && !rs.twisting_at_limit[p] ? rl.kw * abar * arm * arm : 0.0;
        rs.stiffness_rolling[p] = kr_e;
        rs.stiffness_twisting[p] = kw_e;
        // V_aff turns both spheres at Omega_inf, which K annihilates; the corrector's V_ref adds the
        // predictor's non-affine rotations.
        rs.stiffness_torque.col(c) = corrector ? Vec6(-apply(kr_e, kw_e, nrm, start.omega_pred.col(i), start.omega_pred.col(j)))
                                               : Vec6::Zero();
    });
}

}  // namespace systems
