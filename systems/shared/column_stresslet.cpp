#include "systems/shared/column_stresslet.hpp"

#include "engine/model/resistance_functions.hpp"
#include "systems/shared/pair_loop.hpp"

namespace systems {

Eigen::Matrix3d column_stresslet(const components::World& world, int column)
{
    using namespace model::resistance;
    const auto& pairs = world.pairs;
    const auto& inter = world.interactions;
    const auto& radius = world.particles.radius;
    const auto& sol = world.linear.solution;
    const int d = world.linear.dofs_per_particle;
    auto velocity = [&](int k) {
        Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
        v.head<3>() = sol.block(static_cast<Eigen::Index>(k) * d, column, 3, 1);
        if (d == 6) v.tail<3>() = sol.block(static_cast<Eigen::Index>(k) * d + 3, column, 3, 1);
        return v;
    };
    return sum_over_pairs(pairs.size(), Mat3(Mat3::Zero()), [&](std::size_t p, Mat3& acc) {
        if (!pairs.tracked[p]) return;
        const int i = pairs.i[p], j = pairs.j[p];
        const auto vi = velocity(i), vj = velocity(j);
        if (pairs.contact[p]) {
            const Vec3 f = -(inter.block_ii[p] * vi + inter.block_ij[p] * vj).head<3>();
            acc += sym(pairs.r.col(static_cast<Eigen::Index>(p)), f);
            return;
        }
        const double zeta = inter.zeta[p], ell = inter.ell[p];
        if (zeta == 0 && ell == 0) return;
        const Vec3 n = pairs.normal.col(static_cast<Eigen::Index>(p));
        acc += stresslet_velocity(pair_coefficients(radius[i], radius[j]), n, zeta, ell, vi.head<3>(), vi.tail<3>(),
                                  vj.head<3>(), vj.tail<3>());
    });
}

}  // namespace systems
