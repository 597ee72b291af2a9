#include "systems/contacts.hpp"

#include "systems/shared/resistance_functions.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace systems {

void Contacts::operator()(engine::World& world) const
{
    using namespace resistance;
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    const auto& flow = world.flow;
    auto& out = world.interactions;
    const std::size_t n = pairs.size();
    if (out.spring_normal.size() != n) out.resize_contact(n);

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t p = range.begin(); p != range.end(); ++p) {
            const auto c = static_cast<Eigen::Index>(p);
            if (!pairs.contact[p]) {
                out.load_contact.col(c).setZero();
                out.spring_force_i.col(c).setZero();
                out.spring_normal[p] = 0;
                continue;
            }
            const double ai = radius[pairs.i[p]], aj = radius[pairs.j[p]];
            const double abar = 0.5 * (ai + aj);
            const Vec3 nrm = pairs.normal.col(c);

            // Springs: f_n = kn abar^2 (-h) along -n on i; f_t = kt abar xi on i.
            const double fn = law.kn * abar * abar * (-pairs.gap[p]);
            const Vec3 ft = law.friction ? Vec3(law.kt * abar * pairs.xi.col(c)) : Vec3::Zero();
            const Vec3 force_i = -fn * nrm + ft;
            Eigen::Matrix<double, 12, 1> load;
            load.segment<3>(0) = force_i;
            load.segment<3>(3) = ai * nrm.cross(ft);
            load.segment<3>(6) = -force_i;
            load.segment<3>(9) = aj * nrm.cross(ft);

            // Dashpot, affine part: -R_d on (0, Omega_inf) for i and (L r, Omega_inf) for j
            // (the uniform translation u_inf(x_i) is in the null space of R_d).
            const auto coeffs = pair_coefficients(ai, aj);
            const double zc = dashpot.zeta_contact, lc = dashpot.ell_contact;
            Eigen::Matrix<double, 6, 1> vi, vj;
            vi << Vec3::Zero(), flow.omega_inf;
            vj << flow.grad_u * pairs.r.col(c), flow.omega_inf;
            const Block6 rii = pair_block(coeffs, ii, nrm, zc, lc);
            const Block6 rij = pair_block(coeffs, ij, nrm, zc, lc);
            const Block6 rjj = pair_block(coeffs, jj, nrm, zc, lc);
            load.segment<6>(0) -= rii * vi + rij * vj;
            load.segment<6>(6) -= rij.transpose() * vi + rjj * vj;

            out.load_contact.col(c) = load;
            out.spring_force_i.col(c) = force_i;
            out.spring_normal[p] = fn;
        }
    });
}

}  // namespace systems
