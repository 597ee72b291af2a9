#include "systems/contacts.hpp"

#include "systems/shared/contact_stiffness.hpp"
#include "systems/shared/pair_loop.hpp"
#include "engine/model/resistance_functions.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace systems {

void Contacts::operator()(components::World& world) const
{
    using namespace model::resistance;
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    const auto& flow = world.flow;
    auto& out = world.interactions;
    const std::size_t n = pairs.size();
    if (out.spring_normal.size() != n) out.resize_contact(n);
    if (implicit_springs && out.stiffness_normal.size() != n) out.resize_stiffness(n);
    const auto& start = world.integrator;
    const double cohesion = law.cohesion / world.control.rate;   // F_c / F_H at the state's rate
    // Inside a stick-slip iteration the trial's states and springs stand for the pair state's.
    const auto& trial = world.contact_trial;
    const auto& springs = trial.active ? trial.spring : pairs.xi;
    const auto& sliding = trial.active ? trial.sliding : pairs.sliding;

    // A re-solve of the iteration redoes the contacts its last pass touched; the others' loads stand.
    const bool partial = trial.active && trial.partial;

    if (implicit_springs) out.has_direction = trial.active;
    for_each_pair(n, [&](std::size_t p) {
        if (partial && !trial.touched[p]) return;
        const auto c = static_cast<Eigen::Index>(p);
        if (!pairs.contact[p]) {
            out.load_contact.col(c).setZero();
            out.spring_force_i.col(c).setZero();
            out.spring_normal[p] = 0;
            if (implicit_springs) {
                out.stiffness_normal[p] = out.stiffness_tangential[p] = 0;
                out.stiffness_direction.col(c).setZero();
                out.stiffness_load.col(c).setZero();
            }
            return;
        }
        const double ai = radius[pairs.i[p]], aj = radius[pairs.j[p]];
        const double abar = 0.5 * (ai + aj);
        const Vec3 nrm = pairs.normal.col(c);

        // Springs: f_n = kn abar^2 (-h) along -n on i; f_t = kt abar xi on i.
        const double fn = law.kn * abar * abar * (-pairs.gap[p]);
        const Vec3 ft = law.friction ? Vec3(law.kt * abar * springs.col(c)) : Vec3::Zero();
        Vec3 force_i = -fn * nrm + ft;
        if (cohesion > 0) force_i += cohesion * nrm;   // pulls i towards j, j towards i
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
        if (!implicit_springs) return;

        // Implicit springs: K and K (V_aff - V_ref), V_aff = (0, Omega_inf, L r, Omega_inf).
        const double kn_e = law.kn * abar;
        double kt_e = law.friction && !sliding[p] ? law.kt * abar : 0.0;
        Vec3 t = Vec3::Zero();
        if (trial.active && sliding[p]) {   // the iteration's sliding contact: stiff across its direction
            kt_e = trial.stiffness[p];
            t = trial.direction.col(c);
        }
        stiffness::Vec12 v;
        v << Vec3::Zero(), flow.omega_inf, flow.grad_u * pairs.r.col(c), flow.omega_inf;
        if (corrector) {
            const auto i = pairs.i[p], j = pairs.j[p];
            v.segment<3>(0) -= start.velocity_pred.col(i);
            v.segment<3>(3) -= flow.omega_inf + start.omega_pred.col(i);
            v.segment<3>(6) -= flow.grad_u * start.pair_r_start.col(c) + start.velocity_pred.col(j);
            v.segment<3>(9) -= flow.omega_inf + start.omega_pred.col(j);
        }
        out.stiffness_normal[p] = kn_e;
        out.stiffness_tangential[p] = kt_e;
        out.stiffness_direction.col(c) = t;
        out.stiffness_load.col(c) = stiffness::apply(kn_e, kt_e, ai, aj, nrm, v, t);
    });
}

SpringRate spring_rate(double ai, double aj, const model::ContactLaw& law, const model::LubricationLaw& dashpot, double drag)
{
    using namespace model::resistance;
    const Vec3 n = Vec3::UnitZ();   // the mobilities do not depend on the direction
    const auto coeffs = pair_coefficients(ai, aj);
    Eigen::Matrix<double, 12, 12> r = Eigen::Matrix<double, 12, 12>::Zero();
    r.topLeftCorner<6, 6>() = pair_block(coeffs, ii, n, dashpot.zeta_contact, dashpot.ell_contact);
    r.block<6, 6>(0, 6) = pair_block(coeffs, ij, n, dashpot.zeta_contact, dashpot.ell_contact);
    r.block<6, 6>(6, 0) = r.block<6, 6>(0, 6).transpose();
    r.bottomRightCorner<6, 6>() = pair_block(coeffs, jj, n, dashpot.zeta_contact, dashpot.ell_contact);
    for (int a = 0; a < 3; ++a) {
        r(a, a) += drag * ai;
        r(a + 3, a + 3) += drag * 4.0 / 3.0 * ai * ai * ai;
        r(a + 6, a + 6) += drag * aj;
        r(a + 9, a + 9) += drag * 4.0 / 3.0 * aj * aj * aj;
    }
    const Eigen::Matrix<double, 12, 12> m = r.inverse();
    // Rows of Bn (approach) and Bt (slip) as in contact_stiffness.hpp.
    Eigen::Matrix<double, 4, 12> b = Eigen::Matrix<double, 4, 12>::Zero();
    const Mat3 q = Mat3::Identity() - n * n.transpose(), nx = cross_matrix(n);
    b.block<1, 3>(0, 0) = -n.transpose();
    b.block<1, 3>(0, 6) = n.transpose();
    b.block<3, 3>(1, 0) = -q;
    b.block<3, 3>(1, 3) = ai * nx;
    b.block<3, 3>(1, 6) = q;
    b.block<3, 3>(1, 9) = aj * nx;
    const Eigen::Matrix4d mb = b * m * b.transpose();
    SpringRate out;
    out.mobility_n = mb(0, 0);
    out.mobility_t = Eigen::SelfAdjointEigenSolver<Mat3>(mb.bottomRightCorner<3, 3>()).eigenvalues().maxCoeff();
    const double abar = 0.5 * (ai + aj);
    out.tangential = law.friction ? law.kt * abar * out.mobility_t : 0.0;
    out.rate = law.contacts ? std::max(out.tangential, law.kn * abar * out.mobility_n) : 0.0;
    if (law.contacts && law.rolling.any()) {
        // Rows of Br (rolling) and Bw (twisting) as in rolling_stiffness.hpp.
        const double arm = model::rolling_arm(ai, aj);
        Eigen::Matrix<double, 4, 12> br = Eigen::Matrix<double, 4, 12>::Zero();
        br.block<3, 3>(0, 3) = arm * nx;
        br.block<3, 3>(0, 9) = -arm * nx;
        br.block<1, 3>(3, 3) = -arm * n.transpose();
        br.block<1, 3>(3, 9) = arm * n.transpose();
        const Eigen::Matrix4d mr = br * m * br.transpose();
        const double m_roll = Eigen::SelfAdjointEigenSolver<Mat3>(mr.topLeftCorner<3, 3>()).eigenvalues().maxCoeff();
        out.rolling = std::max(law.rolling.rolling() ? law.rolling.kr * abar * m_roll : 0.0,
                               law.rolling.twisting() ? law.rolling.kw * abar * mr(3, 3) : 0.0);
        out.rate = std::max(out.rate, out.rolling);
    }
    return out;
}

}  // namespace systems
