#include "systems/lubrication.hpp"

#include "engine/model/resistance_functions.hpp"
#include "systems/shared/pair_loop.hpp"

#include <cmath>

namespace systems {

void Lubrication::operator()(components::World& world) const
{
    using namespace model::resistance;
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    auto& out = world.interactions;
    const Mat3& e = world.flow.strain_rate;
    const std::size_t n = pairs.size();
    if (out.zeta.size() != n) out.resize_resistance(n);
    const bool tangential = law.model == model::LubricationModel::tangential;
    const bool any = law.model != model::LubricationModel::none;

    for_each_pair(n, [&](std::size_t p) {
        const auto c = static_cast<Eigen::Index>(p);
        const double h = pairs.gap[p];
        double zeta = 0, ell = 0;
        bool lubricated = false;
        if (pairs.contact[p]) {
            zeta = law.zeta_contact;
            ell = law.ell_contact;
        } else if (any && pairs.tracked[p] && h > 0 && h < law.h_max) {
            lubricated = true;
            zeta = gap_zeta(h, law.delta) - law.zeta_offset;
            ell = tangential ? gap_ell(h, law.delta) - law.ell_offset : 0.0;
        }
        out.zeta[p] = zeta;
        out.ell[p] = ell;
        if (zeta == 0 && ell == 0) {
            out.block_ii[p].setZero();
            out.block_ij[p].setZero();
            out.block_jj[p].setZero();
            out.load_strain.col(c).setZero();
            return;
        }
        const auto coeffs = pair_coefficients(radius[pairs.i[p]], radius[pairs.j[p]]);
        const Vec3 nrm = pairs.normal.col(c);
        out.block_ii[p] = pair_block(coeffs, ii, nrm, zeta, ell);
        out.block_ij[p] = pair_block(coeffs, ij, nrm, zeta, ell);
        out.block_jj[p] = pair_block(coeffs, jj, nrm, zeta, ell);
        if (lubricated)
            out.load_strain.col(c) = strain_load(coeffs, nrm, e, zeta, ell);
        else
            out.load_strain.col(c).setZero();
    });
}

}  // namespace systems
