#include "systems/brownian_force.hpp"

#include "engine/model/random_stream.hpp"
#include "systems/shared/pair_loop.hpp"

#include <Eigen/Cholesky>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace systems {

namespace {

using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

}  // namespace

// A vector of covariance A for a symmetric positive semi-definite A, from normal numbers z:
// A = P^T L D L^T P (Eigen's pivoted LDL^T), so P^T L D^(1/2) z.  Round-off can leave an entry of
// D slightly negative where A is singular (a pair's rigid motions): it counts as zero.
Vec12 correlated_force(const Mat12& a, const Vec12& z)
{
    const Eigen::LDLT<Mat12> ldlt(a);
    const Vec12 scaled = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt().cwiseProduct(z);
    Vec12 y = ldlt.matrixL() * scaled;
    return ldlt.transpositionsP().transpose() * y;
}

void BrownianForce::operator()(components::World& world) const
{
    auto& out = world.brownian;
    const auto& pairs = world.pairs;
    const auto& inter = world.interactions;
    const auto& radius = world.particles.radius;
    const auto& pp = world.particle_pairs;
    const std::size_t n = world.particles.size(), n_pairs = pairs.size();
    const double dt = world.integrator.dt_pending;
    const double kt = 1.0 / world.control.rate;   // kT / (F_H a) = F_0 / F_H
    const double amplitude = std::sqrt(2.0 * kt / dt);
    const auto step = static_cast<std::uint64_t>(world.clock.step);
    const model::RandomNumbers random(out.seed);

    out.pair_force.resize(12, static_cast<Eigen::Index>(n_pairs));
    for_each_pair(n_pairs, [&](std::size_t p) {
        const auto c = static_cast<Eigen::Index>(p);
        if (!(pairs.contact[p] || inter.zeta[p] != 0 || inter.ell[p] != 0)) {
            out.pair_force.col(c).setZero();
            return;
        }
        Mat12 a;
        a << inter.block_ii[p], inter.block_ij[p], inter.block_ij[p].transpose(), inter.block_jj[p];
        Vec12 z;
        random.fill(step, model::RandomStream::pair, static_cast<std::uint64_t>(pairs.i[p]),
                    static_cast<std::uint64_t>(pairs.j[p]), 12, z);
        out.pair_force.col(c) = amplitude * correlated_force(a, z);
    });

    // Per particle: its drag's share, then its pairs' in the fixed pair order of the solve.
    out.force.resize(6, static_cast<Eigen::Index>(n));
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t k) {
        const auto col = static_cast<Eigen::Index>(k);
        const double ak = radius[col];
        Eigen::Matrix<double, 6, 1> z;
        random.fill(step, model::RandomStream::particle, k, 0, 6, z);
        Eigen::Matrix<double, 6, 1> f;
        f << std::sqrt(drag * ak) * z.head<3>(), std::sqrt(drag * 4.0 / 3.0 * ak * ak * ak) * z.tail<3>();
        f *= amplitude;
        for (int q = pp.start[k]; q < pp.start[k + 1]; ++q) {
            const auto p = static_cast<Eigen::Index>(pp.pair[static_cast<std::size_t>(q)]);
            f += out.pair_force.col(p).segment<6>(pp.second[static_cast<std::size_t>(q)] ? 6 : 0);
        }
        out.force.col(col) = f;
    });
    out.drawn = true;
}

}  // namespace systems
