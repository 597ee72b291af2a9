#include "systems/stress.hpp"

#include "engine/model/units.hpp"
#include "systems/shared/column_stresslet.hpp"
#include "systems/shared/contact_stiffness.hpp"
#include "systems/shared/pair_loop.hpp"
#include "engine/model/resistance_functions.hpp"

#include <algorithm>

namespace systems {

namespace {

struct Parts {
    Eigen::Matrix3d hydro = Eigen::Matrix3d::Zero(), contact = Eigen::Matrix3d::Zero(),
                    repulsive = Eigen::Matrix3d::Zero(), contact_of_repulsion = Eigen::Matrix3d::Zero();
    Parts& operator+=(const Parts& o)
    {
        hydro += o.hydro;
        contact += o.contact;
        repulsive += o.repulsive;
        contact_of_repulsion += o.contact_of_repulsion;
        return *this;
    }
};

}  // namespace

void Stress::operator()(components::World& world) const
{
    using namespace model::resistance;
    if (when == When::step_head && !world.stress_request.head) return;
    if (when == When::corrector && !world.stress_request.corrector) return;
    const auto& pairs = world.pairs;
    const auto& inter = world.interactions;
    const auto& radius = world.particles.radius;
    const auto& sol = world.linear.solution;
    const int d = world.linear.dofs_per_particle;
    const Mat3& e = world.flow.strain_rate;

    // Non-affine velocity of particle k driven by right-hand side `origin`.
    auto velocity = [&](int k, int origin, Vec3& u, Vec3& w) {
        u = sol.block(static_cast<Eigen::Index>(k) * d, origin, 3, 1);
        w = d == 6 ? Vec3(sol.block(static_cast<Eigen::Index>(k) * d + 3, origin, 3, 1)) : Vec3::Zero();
    };

    const bool has_repulsion = inter.repulsion.size() == pairs.size();
    const double spring_c = world.linear.spring_coefficient;
    const Parts sums = sum_over_pairs(pairs.size(), Parts{}, [&](std::size_t p, Parts& acc) {
        if (!pairs.tracked[p]) return;
        const auto c = static_cast<Eigen::Index>(p);
        const int i = pairs.i[p], j = pairs.j[p];
        const Vec3 n = pairs.normal.col(c);
        const Vec3 direction = inter.has_direction ? Vec3(inter.stiffness_direction.col(c)) : Vec3::Zero();
        const Vec3 r = pairs.r.col(c);

        // Repulsion dipole: sym(r F^R_i) with F^R_i = -f_R n.
        if (has_repulsion) acc.repulsive -= inter.repulsion[p] * pairs.distance[p] * (n * n.transpose());

        if (pairs.contact[p]) {
            // Contact force on i with the dashpot at the total velocities:
            // F^C_i = (springs + affine dashpot) - [R^ii dV_i + R^ij dV_j]_force.
            Eigen::Matrix<double, 6, 1> vi = Eigen::Matrix<double, 6, 1>::Zero(), vj = vi;
            for (int o = 0; o < 3; ++o) {
                Vec3 u, w;
                velocity(i, o, u, w);
                vi.head<3>() += u;
                vi.tail<3>() += w;
                velocity(j, o, u, w);
                vj.head<3>() += u;
                vj.tail<3>() += w;
            }
            Vec3 f = inter.load_contact.col(c).head<3>() - (inter.block_ii[p] * vi + inter.block_ij[p] * vj).head<3>();
            if (spring_c > 0) {
                // Implicit springs: the force the solve used, less c K (V_aff + dV - V_ref).
                stiffness::Vec12 v;
                v << vi, vj;
                f -= spring_c * (inter.stiffness_load.col(c).head<3>() +
                                 stiffness::apply(inter.stiffness_normal[p], inter.stiffness_tangential[p], radius[i],
                                                  radius[j], n, v, direction).head<3>());
            }
            acc.contact += sym(r, f);
            if (rate_split) {
                // The same resistance against the repulsion-driven velocities alone.
                Eigen::Matrix<double, 6, 1> ri, rj;
                Vec3 u, w;
                velocity(i, 2, u, w);
                ri << u, w;
                velocity(j, 2, u, w);
                rj << u, w;
                Vec3 g = (inter.block_ii[p] * ri + inter.block_ij[p] * rj).head<3>();
                if (spring_c > 0) {
                    stiffness::Vec12 v;
                    v << ri, rj;
                    g += spring_c * stiffness::apply(inter.stiffness_normal[p], inter.stiffness_tangential[p], radius[i],
                                                     radius[j], n, v, direction).head<3>();
                }
                acc.contact_of_repulsion -= sym(r, g);
            }
            return;
        }
        const double zeta = inter.zeta[p], ell = inter.ell[p];
        if (zeta == 0 && ell == 0) return;
        const auto coeffs = pair_coefficients(radius[i], radius[j]);
        acc.hydro += stresslet_strain(coeffs, n, e, zeta, ell);
        Mat3* target[3] = {&acc.hydro, &acc.contact, &acc.repulsive};
        for (int o = 0; o < 3; ++o) {
            Vec3 ui, wi, uj, wj;
            velocity(i, o, ui, wi);
            velocity(j, o, uj, wj);
            *target[o] += stresslet_velocity(coeffs, n, zeta, ell, ui, wi, uj, wj);
        }
    });

    auto& out = world.*into;
    // The thermal force's column (a step's split head solve): its stresslet at the step's start,
    // which the corrector's completes (BrownianStress).
    out.has_brownian = sol.cols() == 4;
    out.brownian.setZero();
    out.brownian_start = out.has_brownian ? column_stresslet(world, 3) : Eigen::Matrix3d::Zero();
    out.hydrodynamic = 2.0 * e / (6.0 * model::pi) + sums.hydro / volume;
    out.contact = sums.contact / volume;
    out.repulsive = sums.repulsive / volume;
    out.contact_of_repulsion = sums.contact_of_repulsion / volume;
    out.rate = world.control.rate;
    out.valid = true;

    int contacts = 0, sliding = 0;
    double overlap = 0, stretch = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        if (!pairs.contact[p]) continue;
        ++contacts;
        sliding += pairs.sliding[p];
        overlap = std::max(overlap, radius[pairs.i[p]] + radius[pairs.j[p]] - pairs.distance[p]);
        stretch = std::max(stretch, pairs.xi.col(static_cast<Eigen::Index>(p)).norm());
    }
    out.contacts = contacts;
    out.sliding = sliding;
    out.max_overlap = overlap;
    out.max_stretch = stretch;
}

}  // namespace systems
