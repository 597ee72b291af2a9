// energy_balance_test.cpp: the instantaneous energy balance of physics.md 13.10 on random
// bidisperse clusters without contacts (radii 1 and 1.4, reduced gaps 0.005-0.4, isolated in
// a large box), in simple shear and planar extension:
//   V (sigma - 2 eta0 D):D = Q + sum_pairs F^R_i.(U_j* - U_i),
//   Q = dV.R.dV - 2 dV.b_E + sum_lub E:M:E >= 0,
// and, without repulsion, V (sigma - 2 eta0 D):D = sum E:M:E - dV.R.dV >= 0; and on clusters with
// overlapping frictional contacts, explicit and implicit springs, the balance with the dashpots'
// dissipation and the springs' power (contact_balance below), with rolling and twisting springs
// (physics.md 5.8) and without.
// Hydrodynamic units: sigma in F_H/a^2, 2 eta0 D = 2D/(6 pi), V in a^3.
// Both sides use the code's coefficients, so this proves the stress consistent with the
// resistance matrix (a stresslet term of the wrong family breaks it), not the coefficients
// themselves: those are checked against the independent dense system of
// cluster_known_answer_test.cpp and the bidisperse reference files.
#include "engine/model/units.hpp"
#include "engine/model/resistance_functions.hpp"
#include "systems/shared/contact_stiffness.hpp"
#include "systems/shared/rolling_stiffness.hpp"
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace {

using test_support::sci;

using model::FlowType;
using Vec3 = Eigen::Vector3d;

// A connected random cluster in a 30^3 box: each new sphere (radius 1 or 1.4 with equal odds)
// sits at a reduced gap in [min_gap, max_gap] from a random earlier sphere, in a random
// direction, and keeps a reduced gap >= min_gap from every other sphere.
io::Configuration random_cluster(int n, std::uint64_t seed, double min_gap = 0.005, double max_gap = 0.4)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    io::Configuration c;
    c.lx = c.ly = c.lz = 30;
    c.position.resize(3, n);
    c.radius.resize(n);
    c.position.col(0) = Vec3(15, 15, 15);
    c.radius[0] = 1.0;
    int placed = 1;
    while (placed < n) {
        const double a = u01(rng) < 0.5 ? 1.0 : 1.4;
        const int k = static_cast<int>(u01(rng) * placed);
        Vec3 dir(gauss(rng), gauss(rng), gauss(rng));
        dir.normalize();
        const double h = min_gap + (max_gap - min_gap) * u01(rng);
        const Vec3 x = c.position.col(k) + 0.5 * (a + c.radius[k]) * (2 + h) * dir;
        bool ok = true;
        for (int m = 0; m < placed && ok; ++m)
            ok = (x - c.position.col(m)).norm() / (0.5 * (a + c.radius[m])) - 2 >= min_gap;
        if (!ok) continue;
        c.position.col(placed) = x;
        c.radius[placed] = a;
        ++placed;
    }
    return c;
}

struct Balance {
    double lhs = 0;        // V (sigma - 2 eta0 D):D
    double q = 0;          // hydrodynamic dissipation
    double eme = 0;        // sum over lubricated pairs of E:M:E
    double rdr = 0;        // dV.R.dV
    double repulsion = 0;  // sum over tracked pairs of F^R_i.(U_j* - U_i)
    int lubricated = 0, contacts = 0;
};

Balance balance(const components::World& w)
{
    using namespace model::resistance;
    const auto& lin = w.linear;
    const auto& pairs = w.pairs;
    const Eigen::Matrix3d& d = w.flow.strain_rate;
    const Eigen::Matrix3d& l = w.flow.grad_u;
    const int dofs = lin.dofs_per_particle;
    Balance b;

    const Eigen::Matrix3d particle_stress = w.stress.total() - 2.0 * d / (6.0 * model::pi);
    b.lhs = w.cell.volume() * (particle_stress.array() * d.array()).sum();

    const Eigen::VectorXd dv = lin.solution.rowwise().sum();
    const Eigen::VectorXd b_e = lin.rhs.col(0);
    b.rdr = dv.dot(systems::symmetric_multiply(lin, dv));

    const bool has_repulsion = w.interactions.repulsion.size() == pairs.size();
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const auto c = static_cast<Eigen::Index>(p);
        b.contacts += pairs.contact[p];
        const int i = pairs.i[p], j = pairs.j[p];
        const Vec3 n = pairs.normal.col(c);
        const double zeta = w.interactions.zeta[p], ell = w.interactions.ell[p];
        if (!pairs.contact[p] && (zeta != 0 || ell != 0)) {
            ++b.lubricated;
            b.eme += strain_dissipation(pair_coefficients(w.particles.radius[i], w.particles.radius[j]), n, d, zeta, ell);
        }
        if (has_repulsion && pairs.tracked[p]) {
            const Vec3 du_i = dv.segment<3>(static_cast<Eigen::Index>(dofs) * i);
            const Vec3 du_j = dv.segment<3>(static_cast<Eigen::Index>(dofs) * j);
            const Vec3 relative = l * pairs.r.col(c) + du_j - du_i;
            b.repulsion += -w.interactions.repulsion[p] * n.dot(relative);
        }
    }
    b.q = b.rdr - 2.0 * dv.dot(b_e) + b.eme;
    return b;
}

using test_support::flow_name;

}  // namespace

TEST(EnergyBalance, ParticleStressPowerEqualsDissipationPlusRepulsivePowerOnRandomBidisperseClusters)
{
    double worst = 0;
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        for (const std::uint64_t seed : {11u, 12u, 13u}) {
            SCOPED_TRACE(std::string(flow_name(flow)) + " seed " + std::to_string(seed));
            const auto config = random_cluster(25, seed);
            auto sim = test_support::make_simulation(test_support::reference_scene(flow, 0.05), config);
            sim->program->evaluate(sim->world);
            const Balance b = balance(sim->world);
            ASSERT_EQ(b.contacts, 0);
            ASSERT_GE(b.lubricated, 24);
            EXPECT_GT(b.q, 0.0);
            EXPECT_NE(b.repulsion, 0.0);
            const double scale = std::max({std::abs(b.lhs), std::abs(b.q), std::abs(b.repulsion), b.eme});
            const double err = std::abs(b.lhs - (b.q + b.repulsion)) / scale;
            EXPECT_LT(err, 1e-8) << "lhs " << b.lhs << " Q " << b.q << " repulsive power " << b.repulsion;
            worst = std::max(worst, err);
        }
    }
    RecordProperty("max_relative_error", sci(worst));
}

TEST(EnergyBalance, WithoutInterparticleForcesParticleStressPowerIsStrainDissipationMinusVelocityDissipation)
{
    double worst = 0;
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        for (const std::uint64_t seed : {21u, 22u, 23u}) {
            SCOPED_TRACE(std::string(flow_name(flow)) + " seed " + std::to_string(seed));
            auto scene = test_support::reference_scene(flow, 0.05);
            scene.physics.repulsion = false;
            const auto config = random_cluster(25, seed);
            auto sim = test_support::make_simulation(scene, config);
            sim->program->evaluate(sim->world);
            const Balance b = balance(sim->world);
            ASSERT_EQ(b.contacts, 0);
            ASSERT_GE(b.lubricated, 24);
            EXPECT_EQ(b.repulsion, 0.0);
            EXPECT_EQ(sim->world.linear.rhs.col(2).cwiseAbs().maxCoeff(), 0.0);
            EXPECT_GT(b.lhs, 0.0);
            const double err = std::abs(b.lhs - (b.eme - b.rdr)) / b.eme;
            EXPECT_LT(err, 1e-8) << "lhs " << b.lhs << " EME " << b.eme << " dV.R.dV " << b.rdr;
            // The general identity reduces to this one.
            EXPECT_LT(std::abs(b.lhs - b.q) / b.eme, 1e-8);
            worst = std::max(worst, err);
        }
    }
    RecordProperty("max_relative_error", sci(worst));
}

namespace {

// The balance with contacts (physics.md 13.10): V (sigma - 2 eta0 D):D = Q_h + sum_contacts
// (D_d + P_S) + sum_pairs P_R + C, each term from the solution and the pair loads:
//   Q_h  the drag and lubrication dissipation, dV.R_h.dV - 2 dV.b_E + sum_lub E:M:E, with R_h the
//        matrix less the dashpots' blocks and the implicit springs' c K;
//   D_d  a contact's dashpot dissipation V_p.R_d.V_p >= 0, V_p = V_inf,p + dV_p its total
//        generalised velocities, V_inf,p = (0, Omega_inf, L r, Omega_inf);
//   P_S  the power taken by its spring, -S.V_p, S the spring load the solve used (less
//        c K (V_aff + dV - V_ref) with implicit springs);
//   P_R  the repulsion's, as above;
//   C    Omega_inf . (T_i + T_j - r x F_i) of each contact's load: the couple its forces leave
//        when the spheres overlap (r shorter than a_i + a_j), small;
//   P_W  the power taken by the rolling and twisting springs (physics.md 5.8), -T.Omega_p with T
//        the torques the solve used (less c K (V_aff + dV - V_ref) with implicit springs).
struct ContactBalance {
    double lhs = 0, q_h = 0, dashpot = 0, springs = 0, repulsion = 0, couple = 0, rolling = 0;
    int contacts = 0;
};

ContactBalance contact_balance(const components::World& w)
{
    using namespace model::resistance;
    using Vec12 = systems::stiffness::Vec12;
    using Mat12 = Eigen::Matrix<double, 12, 12>;
    const auto& lin = w.linear;
    const auto& pairs = w.pairs;
    const auto& inter = w.interactions;
    const auto& radius = w.particles.radius;
    const Eigen::Matrix3d& d = w.flow.strain_rate;
    const Eigen::Matrix3d& l = w.flow.grad_u;
    const int dofs = lin.dofs_per_particle;
    EXPECT_EQ(dofs, 6);
    const double c = lin.spring_coefficient;
    ContactBalance b;
    b.lhs = w.cell.volume() * ((w.stress.total() - 2.0 * d / (6.0 * model::pi)).array() * d.array()).sum();

    const Eigen::VectorXd dv = lin.solution.rowwise().sum();
    double not_hydrodynamic = 0;   // dV.(R_d + c K).dV of the contacts, inside lin's values
    double eme = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const auto col = static_cast<Eigen::Index>(p);
        const int i = pairs.i[p], j = pairs.j[p];
        const Vec3 n = pairs.normal.col(col), r = pairs.r.col(col);
        Vec12 dvp;
        dvp << dv.segment<6>(6 * i), dv.segment<6>(6 * j);
        if (!pairs.contact[p]) {
            const double zeta = inter.zeta[p], ell = inter.ell[p];
            if (zeta != 0 || ell != 0) eme += strain_dissipation(pair_coefficients(radius[i], radius[j]), n, d, zeta, ell);
            if (pairs.tracked[p] && inter.repulsion.size() == pairs.size())
                b.repulsion += -inter.repulsion[p] * n.dot(l * r + dvp.segment<3>(6) - dvp.segment<3>(0));
            continue;
        }
        ++b.contacts;
        Mat12 rd;
        rd << inter.block_ii[p], inter.block_ij[p], inter.block_ij[p].transpose(), inter.block_jj[p];
        Vec12 vinf;
        vinf << Vec3::Zero(), w.flow.omega_inf, l * r, w.flow.omega_inf;
        const Vec12 vp = vinf + dvp;
        Vec12 spring = inter.load_contact.col(col) + rd * vinf;   // less the dashpot's affine load
        const Vec3 t = inter.has_direction ? Vec3(inter.stiffness_direction.col(col)) : Vec3::Zero();
        if (c > 0) {
            const Vec12 kdv = systems::stiffness::apply(inter.stiffness_normal[p], inter.stiffness_tangential[p],
                                                        radius[i], radius[j], n, dvp, t);
            spring -= c * (inter.stiffness_load.col(col) + kdv);
            not_hydrodynamic += c * dvp.dot(kdv);
        }
        not_hydrodynamic += dvp.dot(rd * dvp);
        b.dashpot += vp.dot(rd * vp);
        b.springs += -spring.dot(vp);
        if (w.rolling.enabled) {
            const auto& rs = w.rolling;
            Eigen::Matrix<double, 6, 1> torque = rs.torque.col(col);
            if (c > 0) {
                const auto kd = systems::rolling_stiffness::apply(rs.stiffness_rolling[p], rs.stiffness_twisting[p], n,
                                                                  dvp.segment<3>(3), dvp.segment<3>(9));
                torque -= c * (rs.stiffness_torque.col(col) + kd);
                not_hydrodynamic += c * (dvp.segment<3>(3).dot(kd.head<3>()) + dvp.segment<3>(9).dot(kd.tail<3>()));
            }
            b.rolling += -(torque.head<3>().dot(vp.segment<3>(3)) + torque.tail<3>().dot(vp.segment<3>(9)));
        }
        const Vec12 g = spring - rd * vp;   // the contact's whole load
        b.couple += w.flow.omega_inf.dot(g.segment<3>(3) + g.segment<3>(9) - r.cross(Vec3(g.segment<3>(0))));
        if (pairs.tracked[p] && inter.repulsion.size() == pairs.size())
            b.repulsion += -inter.repulsion[p] * n.dot(l * r + dvp.segment<3>(6) - dvp.segment<3>(0));
    }
    b.q_h = dv.dot(systems::symmetric_multiply(lin, dv)) - not_hydrodynamic - 2.0 * dv.dot(lin.rhs.col(0)) + eme;
    return b;
}

}  // namespace

namespace {

// Clusters with overlapping contacts, stepped until their springs carry load, in both flows and
// with both spring integrators (the implicit ones with the stick-slip iteration), under the
// contact law `law` sets; with `mu_rolling` > 0 rolling and twisting springs too.  Returns the
// worst relative error.
double check_contact_balance(double mu_rolling, const std::function<void(io::Scene&)>& law = {})
{
    double worst = 0;
    for (const auto integrator : {model::ContactIntegrator::explicit_springs, model::ContactIntegrator::implicit_springs}) {
        for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
            for (const std::uint64_t seed : {31u, 32u}) {
                const bool implicit = integrator == model::ContactIntegrator::implicit_springs;
                SCOPED_TRACE(std::string(flow_name(flow)) + (implicit ? " implicit" : " explicit") + " seed " +
                             std::to_string(seed));
                auto scene = test_support::reference_scene(flow, 0.05);
                scene.numerics.contact_integrator = integrator;
                scene.numerics.solver = model::Solver::direct;
                scene.numerics.fixed_dt = 1e-5;
                scene.physics.mu_static = scene.physics.mu_dynamic = 0.2;
                scene.physics.mu_rolling = scene.physics.mu_twisting = mu_rolling;
                if (law) law(scene);
                auto sim = test_support::make_simulation(scene, random_cluster(25, seed, -0.05, 0.02));
                sim->world.integrator.next_stop = 1e300;
                for (int k = 0; k < 10; ++k) sim->program->step(sim->world);
                sim->program->evaluate(sim->world);
                const ContactBalance b = contact_balance(sim->world);
                EXPECT_GE(b.contacts, 5);
                EXPECT_GT(b.q_h, 0.0);
                EXPECT_GT(b.dashpot, 0.0);
                EXPECT_NE(b.springs, 0.0);
                EXPECT_EQ(b.rolling != 0.0, mu_rolling > 0);
                const double rhs = b.q_h + b.dashpot + b.springs + b.repulsion + b.couple + b.rolling;
                const double scale = std::max({std::abs(b.lhs), b.q_h, b.dashpot, std::abs(b.springs), std::abs(b.repulsion),
                                               std::abs(b.rolling)});
                const double err = std::abs(b.lhs - rhs) / scale;
                std::printf("%s %s seed %d: contacts %d lhs %.6e Q_h %.3e dashpot %.3e springs %.3e repulsion %.3e couple %.3e "
                            "rolling %.3e err %.2e\n",
                            flow_name(flow), implicit ? "implicit" : "explicit", static_cast<int>(seed), b.contacts, b.lhs, b.q_h,
                            b.dashpot, b.springs, b.repulsion, b.couple, b.rolling, err);
                EXPECT_LT(err, 1e-8);
                EXPECT_LT(std::abs(b.couple), 1e-2 * scale) << "the overlap's couple is small";
                worst = std::max(worst, err);
            }
        }
    }
    return worst;
}

}  // namespace

// The power the flow puts in is the drag, lubrication and dashpot dissipation plus what the
// springs and the repulsion take, to round-off.
TEST(EnergyBalance, WithContactsStressPowerIsDissipationPlusSpringAndRepulsivePower)
{
    RecordProperty("max_relative_error", sci(check_contact_balance(0)));
}

// ... and what the rolling and twisting springs take (physics.md 5.8).
TEST(EnergyBalance, WithRollingAndTwistingResistanceStressPowerIsDissipationPlusTheirSpringsPowerToo)
{
    RecordProperty("max_relative_error", sci(check_contact_balance(0.2)));
}

// ... and under the other tangential laws and with cohesion (physics.md 5.5-5.7), whose forces
// enter the contact load as the springs' do.
TEST(EnergyBalance, UnderTheCriticalLoadAndBoundedLawsAndWithCohesionTheBalanceHoldsToo)
{
    double worst = 0;
    worst = std::max(worst, check_contact_balance(0, [](io::Scene& s) {
        s.physics.friction = model::FrictionLaw::critical_load;
        s.physics.critical_load = 0.5;
    }));
    worst = std::max(worst, check_contact_balance(0, [](io::Scene& s) {
        s.physics.friction = model::FrictionLaw::bounded;
        s.physics.max_tangential_force = 0.5;
    }));
    worst = std::max(worst, check_contact_balance(0, [](io::Scene& s) { s.physics.cohesion = 2.0; }));
    RecordProperty("max_relative_error", sci(worst));
}
