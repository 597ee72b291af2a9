// implicit_springs_test.cpp: the implicit contact springs of physics.md 8.5.
// - K against finite differences of the contact system's own spring load along a motion of the
//   pair (material stiffness plus the turning of the normal), its symmetry, positivity and null
//   space, and the blocks against the product;
// - the isolated contact's mobilities without a dashpot against the drag-only closed form;
// - a doublet of two sticking spheres under shear and planar extension: the tangential spring
//   force follows the rigid-doublet force of force and torque balance at kt M_t dt = 100 and
//   1000 with no oscillation, where the explicit springs at the same step do not;
// - one implicit step from a thickened state equals the explicit one to O(dt^2);
// - a sliding contact whose slip reverses in one long step sticks again (the implicit law).
#include "engine/model/cell_geometry.hpp"
#include "systems/contacts.hpp"
#include "systems/integrate.hpp"
#include "systems/lubrication.hpp"
#include "systems/pair_update.hpp"
#include "systems/shared/contact_stiffness.hpp"
#include "tests/support/doublet.hpp"
#include "tests/support/reference_world.hpp"
#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

namespace {

using model::FlowType;
using Vec3 = Eigen::Vector3d;
using Vec12 = systems::stiffness::Vec12;
using Mat12 = Eigen::Matrix<double, 12, 12>;

using test_support::two_spheres;

Mat12 full_stiffness(double kn_e, double kt_e, double ai, double aj, const Vec3& n)
{
    using namespace systems;
    Mat12 k;
    k.topLeftCorner<6, 6>() = stiffness::block(kn_e, kt_e, ai, aj, n, model::resistance::ii);
    k.topRightCorner<6, 6>() = stiffness::block(kn_e, kt_e, ai, aj, n, model::resistance::ij);
    k.bottomLeftCorner<6, 6>() = k.topRightCorner<6, 6>().transpose();
    k.bottomRightCorner<6, 6>() = stiffness::block(kn_e, kt_e, ai, aj, n, model::resistance::jj);
    return k;
}

// The spring load of pair 0 (the flow is off, so the dashpot adds nothing).
Vec12 spring_load(const components::World& w) { return w.interactions.load_contact.col(0); }

}  // namespace

// Move a fresh contact by eps along a generalised velocity v (positions by U eps, the spring by
// the slip eps, through the pair-update and contact systems): the load changes by
// eps (-K v + g), g the turning of the normal force -f_n dn (dn = Q dU / r).
TEST(ContactStiffness, MatchesFiniteDifferencesOfTheContactSystemsSpringLoad)
{
    const double ai = 1.0, aj = 1.4;
    const Vec3 ci(15, 15, 15);
    const Vec3 n0 = Vec3(0.3, -0.5, 0.8).normalized();
    auto scene = test_support::reference_scene(FlowType::shear, 0.05);
    scene.physics.repulsion = false;
    auto sim = test_support::make_simulation(scene, two_spheres(ci, ai, ci + (ai + aj - 0.01) * n0, aj));
    auto& w = sim->world;
    w.flow.grad_u.setZero();
    w.flow.strain_rate.setZero();
    w.flow.omega_inf.setZero();
    w.integrator.next_stop = 1e300;
    model::ContactLaw law;
    law.kn = *scene.physics.kn;
    law.kt = *scene.physics.kt;
    systems::Contacts contacts;
    contacts.law = law;
    contacts.dashpot = io::make_lubrication_law(scene.physics, law.kn);
    contacts.implicit_springs = true;
    contacts(w);
    ASSERT_EQ(w.pairs.contact.at(0), 1);
    const Vec12 g0 = spring_load(w);
    const Vec3 n = w.pairs.normal.col(0);
    const double r = w.pairs.distance[0], abar = 0.5 * (ai + aj);
    const double kn_e = w.interactions.stiffness_normal[0], kt_e = w.interactions.stiffness_tangential[0];
    EXPECT_DOUBLE_EQ(kn_e, law.kn * abar);
    EXPECT_DOUBLE_EQ(kt_e, law.kt * abar);

    Vec12 v;
    v << 0.3, -0.2, 0.5, 0.7, 0.1, -0.4, -0.6, 0.25, 0.1, -0.3, 0.9, 0.2;
    const double eps = 1e-7;
    const Vec3 x0i = w.particles.position.col(0), x0j = w.particles.position.col(1);
    w.particles.velocity_na.col(0) = v.segment<3>(0);
    w.particles.omega_na.col(0) = v.segment<3>(3);
    w.particles.velocity_na.col(1) = v.segment<3>(6);
    w.particles.omega_na.col(1) = v.segment<3>(9);
    systems::StepControl control;
    control.fixed_dt = eps;
    systems::StepStart{control}(w);
    w.particles.position.col(0) = x0i + eps * v.segment<3>(0);
    w.particles.position.col(1) = x0j + eps * v.segment<3>(6);
    systems::PairUpdate{systems::PairStage::euler, scene.physics.lub_max_gap, law}(w);
    contacts(w);
    const Vec12 rate = (spring_load(w) - g0) / eps;

    const double fn = law.kn * abar * abar * (-(r / abar - 2.0));
    const Vec3 du = v.segment<3>(6) - v.segment<3>(0);
    const Vec3 turn = -fn * (du - n.dot(du) * n) / r;   // on i
    Vec12 expected = -systems::stiffness::apply(kn_e, kt_e, ai, aj, n, v);
    expected.segment<3>(0) += turn;
    expected.segment<3>(6) -= turn;
    const double scale = expected.norm();
    EXPECT_LT((rate - expected).norm(), 1e-5 * scale) << "rate\n" << rate.transpose() << "\nexpected\n" << expected.transpose();
    // The material stiffness is most of it: the turning of the normal alone is far off.
    Vec12 turning_only = Vec12::Zero();
    turning_only.segment<3>(0) = turn;
    turning_only.segment<3>(6) = -turn;
    EXPECT_GT((rate - turning_only).norm(), 0.5 * scale);
}

TEST(ContactStiffness, IsSymmetricPositiveSemiDefiniteWithTranslationAndTouchingRotationInItsNullSpace)
{
    const double ai = 1.0, aj = 1.4, kn_e = 3e4, kt_e = 1.2e4;
    const Vec3 n = Vec3(-0.2, 0.9, 0.4).normalized();
    const Mat12 k = full_stiffness(kn_e, kt_e, ai, aj, n);
    EXPECT_LT((k - k.transpose()).norm(), 1e-12 * k.norm());
    const Eigen::SelfAdjointEigenSolver<Mat12> eig(k);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * k.norm());
    // Rank 3: the approach and the two slip components.
    int rank = 0;
    for (int a = 0; a < 12; ++a) rank += eig.eigenvalues()[a] > 1e-9 * k.norm();
    EXPECT_EQ(rank, 3);

    Vec12 shift;
    shift << 0.4, -1.1, 0.3, 0, 0, 0, 0.4, -1.1, 0.3, 0, 0, 0;
    EXPECT_LT((k * shift).norm(), 1e-12 * k.norm());
    // A rigid rotation of two touching spheres about their contact point leaves the springs alone.
    const Vec3 omega(0.3, -0.7, 0.5), contact = ai * n;
    Vec12 spin;
    spin << omega.cross(-contact), omega, omega.cross((ai + aj) * n - contact), omega;
    EXPECT_LT((k * spin).norm(), 1e-12 * k.norm());

    Vec12 v = Vec12::LinSpaced(12, -1.0, 1.3);
    EXPECT_LT((k * v - systems::stiffness::apply(kn_e, kt_e, ai, aj, n, v)).norm(), 1e-12 * k.norm());
    // Without the tangential spring only the normal direction is stiff.
    const Eigen::SelfAdjointEigenSolver<Mat12> normal_only(full_stiffness(kn_e, 0, ai, aj, n));
    EXPECT_NEAR(normal_only.eigenvalues().maxCoeff(), 2 * kn_e, 1e-9 * kn_e);
}

// No dashpot: M_n = 1/a_i + 1/a_j and M_t = 7/4 (1/a_i + 1/a_j) from F = c_sd a U, T = c_sd 4/3 a^3 Omega.
TEST(SpringRate, WithoutDashpotTheMobilitiesAreThoseOfTheDragAlone)
{
    model::ContactLaw law;
    law.kn = 2e4;
    law.kt = 1e4;
    model::LubricationLaw dashpot;
    dashpot.zeta_contact = 0;
    dashpot.ell_contact = 0;
    for (const auto& [ai, aj] : {std::pair{1.0, 1.0}, std::pair{1.0, 1.4}, std::pair{1.4, 1.0}}) {
        const auto r = systems::spring_rate(ai, aj, law, dashpot, 1.0);
        EXPECT_NEAR(r.mobility_n, 1 / ai + 1 / aj, 1e-12);
        EXPECT_NEAR(r.mobility_t, 1.75 * (1 / ai + 1 / aj), 1e-12);
        EXPECT_NEAR(r.rate, std::max(law.kt * r.mobility_t, law.kn * r.mobility_n) * 0.5 * (ai + aj), 1e-6);
    }
    // A dashpot only lowers them.
    dashpot.zeta_contact = 40;
    dashpot.ell_contact = std::log(1e3);
    const auto with = systems::spring_rate(1.0, 1.0, law, dashpot, 1.0);
    EXPECT_LT(with.mobility_t, 3.5);
    EXPECT_LT(with.mobility_n, 2.0);
}

namespace {

// Largest deviation of the spring from the rigid-doublet force over steps [skip, steps), in units
// of 2/7 (the largest rigid force in shear); -1 when the contact slid or opened.
double doublet_deviation(FlowType flow, double theta, double z, model::ContactIntegrator integrator,
                         int steps = 200, int skip = 10, int* sign_changes = nullptr)
{
    test_support::Doublet d(flow, theta, z, 1e-3, integrator);
    auto& w = d.sim->world;
    double worst = 0, last = 0;
    int changes = 0;
    for (int k = 0; k < steps; ++k) {
        d.sim->program->step(w);
        if (!w.pairs.contact[0] || w.pairs.sliding[0]) return -1;
        if (k < skip) continue;
        const Vec3 err = d.spring_force() - d.rigid_force();
        const double along = err.dot(d.rigid_force().normalized());
        if (k > skip && along * last < 0) ++changes;
        last = along;
        worst = std::max(worst, err.norm() / (2.0 / 7.0));
    }
    if (sign_changes) *sign_changes = changes;
    return worst;
}

}  // namespace

TEST(ImplicitSprings, StickingDoubletFollowsTheRigidContactForceWithoutOscillationAtKtMtDt100And1000)
{
    // Shear: the doublet in the compressional quadrant (about 145 degrees) turns with the
    // vorticity; extension: at 60 degrees from the extension axis it turns towards it.
    for (const auto& [flow, theta] : {std::pair{FlowType::shear, 0.8 * M_PI}, std::pair{FlowType::extension, M_PI / 3}}) {
        for (const double z : {100.0, 1000.0}) {
            int changes = -1;
            const double dev = doublet_deviation(flow, theta, z, model::ContactIntegrator::implicit_springs, 200, 10, &changes);
            EXPECT_GE(dev, 0) << test_support::flow_name(flow) << " z = " << z << ": the contact slid or opened";
            EXPECT_LT(dev, 1e-3) << test_support::flow_name(flow) << " z = " << z;
            EXPECT_EQ(changes, 0) << test_support::flow_name(flow) << " z = " << z << ": the error changes sign";
        }
        // At kt M_t dt = 1 both schemes resolve the spring and agree with the rigid force.
        EXPECT_LT(doublet_deviation(flow, theta, 1.0, model::ContactIntegrator::explicit_springs), 2e-3);
        // The explicit springs at kt M_t dt = 100 oscillate to the Coulomb limit or blow up.
        double explicit_dev = 0;
        try {
            explicit_dev = doublet_deviation(flow, theta, 100.0, model::ContactIntegrator::explicit_springs);
        } catch (const std::exception&) {
            explicit_dev = -1;   // non-finite forces or an overlap beyond the limit
        }
        EXPECT_TRUE(explicit_dev < 0 || explicit_dev > 0.1) << explicit_dev;
    }
}

namespace {

// Positions after one fixed step of `dt` from the thickened reference state (conf_N500_contacts,
// kn = 1e4, kt = 5e3, rate 0.05).
Eigen::Matrix3Xd one_step(FlowType flow, double dt, model::ContactIntegrator integrator)
{
    auto scene = test_support::reference_scene(flow, 0.05);
    scene.numerics.contact_integrator = integrator;
    scene.numerics.fixed_dt = dt;
    const auto config = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    auto sim = test_support::make_simulation(scene, config);
    sim->world.integrator.next_stop = 1e300;
    sim->program->step(sim->world);
    return sim->world.particles.position;
}

}  // namespace

TEST(ImplicitSprings, OneStepEqualsTheExplicitStepToSecondOrderInDtWhereBothResolveTheSprings)
{
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        double previous = 0;
        for (const double dt : {2e-5, 1e-5, 5e-6}) {
            const auto imp = one_step(flow, dt, model::ContactIntegrator::implicit_springs);
            const auto exp = one_step(flow, dt, model::ContactIntegrator::explicit_springs);
            const double diff = (imp - exp).colwise().norm().maxCoeff();
            EXPECT_GT(diff, 0) << "the implicit springs changed nothing";
            if (previous > 0) {
                const double order = std::log2(previous / diff);
                EXPECT_NEAR(order, 2.0, 0.3) << test_support::flow_name(flow) << " dt = " << dt;
            }
            previous = diff;
        }
    }
}

namespace {

// A sliding contact (spring at the Coulomb cone's edge along +x, flag set at the step start)
// whose slip over a step of `dt` is `slip` (j's surface against i's), through the Euler pair update.
struct SlidingContact {
    Vec3 xi;
    bool sliding;
};

SlidingContact slide_once(const Vec3& slip, double dt, bool restick_on_reversal)
{
    auto scene = test_support::reference_scene(FlowType::shear, 0.05);
    scene.physics.repulsion = false;
    const double ai = 1.0, aj = 1.0;
    auto sim = test_support::make_simulation(scene, two_spheres({15, 15, 15}, ai, {15, 15, 16.99}, aj));
    auto& w = sim->world;
    w.flow.grad_u.setZero();
    w.flow.omega_inf.setZero();
    model::ContactLaw law;
    law.kn = *scene.physics.kn;
    law.kt = *scene.physics.kt;
    law.restick_on_reversal = restick_on_reversal;
    const double fn = law.kn * 0.01;   // kn abar^2 (-h), h = 1.99 - 2
    const double edge = law.mu_dynamic * fn / law.kt;
    w.pairs.xi.col(0) = Vec3(edge, 0, 0);
    w.pairs.sliding[0] = 1;
    w.particles.velocity_na.setZero();
    w.particles.omega_na.setZero();
    w.particles.velocity_na.col(1) = slip;   // n = e_z: the slip is j's tangential velocity
    systems::StepControl control;
    control.fixed_dt = dt;
    w.integrator.next_stop = 1e300;
    systems::StepStart{control}(w);
    systems::PairUpdate{systems::PairStage::euler, scene.physics.lub_max_gap, law}(w);
    return {w.pairs.xi.col(0), w.pairs.sliding[0] != 0};
}

}  // namespace

// The spring of a sliding contact is mu fn / kt = 0.02 a long.  A slip reversed against it by more
// than twice that in one step flips the explicit Coulomb spring to the opposite edge, still
// sliding; with implicit springs the contact sticks at its edge (as a resolved step would have
// it pass through sticking).  A reversal within the cone sticks either way; a slip along the
// spring keeps it sliding either way.
TEST(ImplicitSprings, ASlidingContactWhoseSlipReversesSticksAgainAtTheConesEdge)
{
    const double edge = 1.0 * 1e4 * 0.01 / 5e3;
    const SlidingContact flipped = slide_once(Vec3(-1, 0, 0), 3 * edge, false);
    EXPECT_TRUE(flipped.sliding);
    EXPECT_NEAR(flipped.xi.x(), -edge, 1e-12);
    const SlidingContact held = slide_once(Vec3(-1, 0, 0), 3 * edge, true);
    EXPECT_FALSE(held.sliding);
    EXPECT_NEAR(held.xi.x(), edge, 1e-12);
    EXPECT_NEAR(held.xi.tail<2>().norm(), 0, 1e-15);
    for (const bool restick : {false, true}) {
        const SlidingContact within = slide_once(Vec3(-1, 0, 0), 0.5 * edge, restick);
        EXPECT_FALSE(within.sliding);
        EXPECT_NEAR(within.xi.x(), 0.5 * edge, 1e-12);
        const SlidingContact along = slide_once(Vec3(1, 0.5, 0), 3 * edge, restick);
        EXPECT_TRUE(along.sliding);
        EXPECT_NEAR(along.xi.norm(), edge, 1e-12);
    }
}
