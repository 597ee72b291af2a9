// rolling_test.cpp: rolling and twisting resistance (physics.md 5.8) through the rolling update
// and the rolling resistance directly, and through the step program:
// - a doublet turned against itself at a fixed relative angular velocity: the rolling torque is
//   l n x kr abar psi with psi = k dt l (Omega_j - Omega_i) x n until kr abar |psi| reaches
//   mu_r f_n, and holds there; the twisting torque likewise along n, to mu_w f_n;
// - the rolling stiffness K against finite differences of the torques along a motion, its
//   symmetry, positivity and null space (the doublet's rigid rotation);
// - the whole path with zero rolling and twisting stiffness gives the trajectory of the scene
//   without them bit for bit; a scene without them builds neither system;
// - an unequal sticking doublet in shear rolls on itself, and with a holding rolling spring it
//   turns as one body.
#include "engine/model/cell_geometry.hpp"
#include "systems/integrate.hpp"
#include "systems/pair_update.hpp"
#include "systems/rolling_resistance.hpp"
#include "systems/rolling_update.hpp"
#include "systems/schedule.hpp"
#include "systems/shared/rolling_stiffness.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace {

using model::FlowType;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

using test_support::two_spheres;

// Two touching spheres (h = -0.01) with the flow switched off, and the rolling systems at hand.
struct RollingBench {
    io::Scene scene;
    std::unique_ptr<test_support::Simulation> sim;
    model::ContactLaw law;
    systems::StepControl control;
    double ai = 1.0, aj = 1.4, abar = 1.2, arm = 2 * 1.4 / 2.4;
    Vec3 n = Vec3(1, 2, 2) / 3.0;

    RollingBench(double mu_r, double kr, double mu_w, double kw, double dt, bool implicit)
    {
        scene = test_support::reference_scene(FlowType::shear, 0.05);
        scene.physics.repulsion = false;
        scene.physics.mu_static = scene.physics.mu_dynamic = 0;   // no sliding spring: the rolling ones alone
        scene.physics.mu_rolling = mu_r;
        scene.physics.kr = kr;
        scene.physics.mu_twisting = mu_w;
        scene.physics.kw = kw;
        const Vec3 xi(15, 15, 15);
        sim = test_support::make_simulation(scene, two_spheres(xi, ai, xi + (2 - 0.01) * abar * n, aj));
        auto& w = sim->world;
        w.flow.grad_u.setZero();
        w.flow.strain_rate.setZero();
        w.flow.omega_inf.setZero();
        w.integrator.next_stop = 1e300;
        law.kn = *scene.physics.kn;
        law.kt = *scene.physics.kt;
        law.friction = false;
        law.rolling = {mu_r, kr, mu_w, kw};
        control.fixed_dt = dt;
        implicit_ = implicit;
    }

    components::World& world() { return sim->world; }

    // One Euler update of the springs at prescribed angular velocities, then the torques.
    void step(const Vec3& oi, const Vec3& oj)
    {
        auto& w = world();
        w.particles.velocity_na.setZero();
        w.particles.omega_na.col(0) = oi;
        w.particles.omega_na.col(1) = oj;
        systems::StepStart{control}(w);
        systems::PairUpdate{systems::PairStage::euler, scene.physics.lub_max_gap, law}(w);
        systems::RollingUpdate{systems::PairStage::euler, law}(w);
        systems::RollingResistance{law, implicit_, false}(w);
    }

private:
    bool implicit_ = false;
};

Mat6 rotation_stiffness(double kr_e, double kw_e, const Vec3& n)
{
    using systems::rolling_stiffness::block;
    Mat6 k;
    k.topLeftCorner<3, 3>() = block(kr_e, kw_e, n, model::resistance::ii);
    k.topRightCorner<3, 3>() = block(kr_e, kw_e, n, model::resistance::ij);
    k.bottomLeftCorner<3, 3>() = k.topRightCorner<3, 3>().transpose();
    k.bottomRightCorner<3, 3>() = block(kr_e, kw_e, n, model::resistance::jj);
    return k;
}

template <class M>
bool same_bits(const M& a, const M& b)
{
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST(Rolling, ARelativeRotationWindsTheRollingSpringUntilMuRTimesTheNormalForceThenHoldsIt)
{
    const double mu_r = 0.05, kr = 3000, dt = 1e-4;
    RollingBench bench(mu_r, kr, 0, 1, dt, false);
    auto& w = bench.world();
    ASSERT_EQ(w.pairs.size(), 1u);
    ASSERT_EQ(w.pairs.contact[0], 1);
    ASSERT_TRUE(w.rolling.enabled);
    const Vec3 n = bench.n;
    const double fn = bench.law.kn * bench.abar * bench.abar * 0.01;
    const Vec3 oi(0.3, -0.1, 0.2), oj(-0.2, 0.4, 0.1);
    const Vec3 rate = bench.arm * (oj - oi).cross(n);   // tangent
    const double limit = mu_r * fn;
    const int first_held = static_cast<int>(std::ceil(limit / (kr * bench.abar * rate.norm() * dt)));
    ASSERT_GT(first_held, 5);
    for (int k = 1; k <= first_held + 10; ++k) {
        SCOPED_TRACE("step " + std::to_string(k));
        bench.step(oi, oj);
        const Vec3 psi = w.rolling.roll.col(0);
        const bool held = k >= first_held;
        EXPECT_EQ(w.rolling.rolling_at_limit[0], held ? 1 : 0);
        const Vec3 expected = held ? Vec3(limit / (kr * bench.abar) * rate.normalized()) : Vec3(k * dt * rate);
        EXPECT_LE((psi - expected).norm(), 1e-12 * expected.norm());
        // The torques: l n x kr abar psi on i, its opposite on j, and no twisting one.
        const Vec6 t = w.rolling.torque.col(0);
        const Vec3 ti = bench.arm * n.cross(kr * bench.abar * psi);
        EXPECT_LE((t.head<3>() - ti).norm(), 1e-12 * ti.norm());
        EXPECT_LE((t.tail<3>() + ti).norm(), 1e-12 * ti.norm());
        EXPECT_LE(std::abs(t.head<3>().dot(n)), 1e-12 * ti.norm());
        // It resists: the torque on i turns i towards j's rotation.
        EXPECT_GT(ti.dot(oj - oi), 0.0);
        if (held) EXPECT_NEAR(ti.norm(), bench.arm * limit, 1e-12 * bench.arm * limit);
    }
}

TEST(Rolling, ARelativeSpinWindsTheTwistingSpringUntilMuWTimesTheNormalForceThenHoldsIt)
{
    const double mu_w = 0.02, kw = 2000, dt = 1e-4;
    RollingBench bench(0, 1, mu_w, kw, dt, false);
    auto& w = bench.world();
    const Vec3 n = bench.n;
    const double fn = bench.law.kn * bench.abar * bench.abar * 0.01;
    const Vec3 oi = -0.3 * n, oj = 0.2 * n + Vec3(0.1, 0.1, -0.15);   // a spin and a (resisted-free) roll
    const double rate = bench.arm * n.dot(oj - oi);
    const double limit = mu_w * fn;
    const int first_held = static_cast<int>(std::ceil(limit / (kw * bench.abar * std::abs(rate) * dt)));
    ASSERT_GT(first_held, 5);
    for (int k = 1; k <= first_held + 10; ++k) {
        SCOPED_TRACE("step " + std::to_string(k));
        bench.step(oi, oj);
        const bool held = k >= first_held;
        EXPECT_EQ(w.rolling.twisting_at_limit[0], held ? 1 : 0);
        const double expected = held ? limit / (kw * bench.abar) : k * dt * rate;
        EXPECT_NEAR(w.rolling.twist[0], expected, 1e-12 * std::abs(expected));
        EXPECT_EQ(w.rolling.roll.col(0).norm(), 0.0) << "mu_r = 0: no rolling spring";
        const Vec6 t = w.rolling.torque.col(0);
        const Vec3 ti = bench.arm * kw * bench.abar * w.rolling.twist[0] * n;
        EXPECT_LE((t.head<3>() - ti).norm(), 1e-12 * ti.norm());
        EXPECT_LE((t.tail<3>() + ti).norm(), 1e-12 * ti.norm());
        EXPECT_GT(ti.dot(oj - oi), 0.0);
    }
}

// Advance the springs by eps along angular velocities v: the torques change by -eps K v.
TEST(RollingStiffness, MatchesFiniteDifferencesOfTheRollingTorquesAndIsSymmetricPositiveSemiDefinite)
{
    const double eps = 1e-6;
    RollingBench bench(10, 3000, 10, 2000, eps, true);   // limits far away
    auto& w = bench.world();
    bench.step(Vec3(0.1, 0.2, -0.3), Vec3(-0.2, 0.1, 0.05));   // a wound spring to start from
    const Vec6 t0 = w.rolling.torque.col(0);
    const double kr_e = w.rolling.stiffness_rolling[0], kw_e = w.rolling.stiffness_twisting[0];
    EXPECT_DOUBLE_EQ(kr_e, 3000 * bench.abar * bench.arm * bench.arm);
    EXPECT_DOUBLE_EQ(kw_e, 2000 * bench.abar * bench.arm * bench.arm);
    Vec6 v;
    v << 0.7, 0.1, -0.4, -0.3, 0.9, 0.2;
    bench.step(v.head<3>(), v.tail<3>());
    const Vec6 rate = (w.rolling.torque.col(0) - t0) / eps;
    const Mat6 k = rotation_stiffness(kr_e, kw_e, bench.n);
    const Vec6 expected = -k * v;
    EXPECT_LT((rate - expected).norm(), 1e-6 * expected.norm()) << rate.transpose() << "\n" << expected.transpose();
    const Vec6 applied = systems::rolling_stiffness::apply(kr_e, kw_e, bench.n, v.head<3>(), v.tail<3>());
    EXPECT_LT((applied - k * v).norm(), 1e-12 * expected.norm());

    EXPECT_LT((k - k.transpose()).cwiseAbs().maxCoeff(), 1e-12 * kr_e);
    const Eigen::SelfAdjointEigenSolver<Mat6> eig(k);
    EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * kr_e);
    // The rigid rotation of the doublet (equal angular velocities) winds neither spring.
    Vec6 rigid;
    rigid << 0.3, -0.5, 0.8, 0.3, -0.5, 0.8;
    EXPECT_LT((k * rigid).norm(), 1e-12 * kr_e);
    // Without twisting resistance a relative spin about n is free too.
    Vec6 spin;
    spin << bench.n, Vec3::Zero();
    EXPECT_LT((rotation_stiffness(kr_e, 0, bench.n) * spin).norm(), 1e-12 * kr_e);
    EXPECT_GT((k * spin).norm(), 0.5 * kw_e);
}

// The whole path with zero rolling and twisting stiffness: every torque and block it adds is
// zero, so the trajectory is bitwise that of the scene without rolling resistance.
TEST(Rolling, WithZeroStiffnessTheFullPathGivesTheTrajectoryOfTheSceneWithoutItBitwise)
{
    const auto config = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    auto scene = test_support::reference_scene(FlowType::shear, 0.05);
    scene.numerics.contact_integrator = model::ContactIntegrator::implicit_springs;
    const auto run = [&](bool with_rolling) {
        auto sim = std::make_unique<test_support::Simulation>();
        simulation::setup_world(sim->world, scene, config);
        auto options = simulation::schedule_options(scene);
        if (with_rolling) {
            options.mu_rolling = options.mu_twisting = 1.0;
            options.kr = options.kw = 0.0;
        }
        sim->program = systems::make_program(options, sim->world);
        EXPECT_EQ(sim->program->schedule_dot().find("rolling") != std::string::npos, with_rolling);
        sim->program->initialise(sim->world);
        auto& w = sim->world;
        w.integrator.next_stop = 1e300;
        for (int k = 0; k < 30; ++k) sim->program->step(w);
        EXPECT_EQ(w.rolling.enabled, with_rolling);
        EXPECT_EQ(w.rolling.roll.cols() > 0, with_rolling) << "storage only where the scene asks for it";
        return sim;
    };
    const auto a = run(false), b = run(true);
    const auto &wa = a->world, &wb = b->world;
    EXPECT_TRUE(same_bits(wa.particles.position, wb.particles.position));
    EXPECT_TRUE(same_bits(wa.particles.omega_na, wb.particles.omega_na));
    EXPECT_TRUE(same_bits(wa.pairs.xi, wb.pairs.xi));
    EXPECT_EQ(wa.clock.time, wb.clock.time);
    EXPECT_GT(std::count(wa.pairs.contact.begin(), wa.pairs.contact.end(), 1), 50);
    EXPECT_GT(wb.rolling.roll.cwiseAbs().maxCoeff(), 0.0) << "the springs wound, at zero stiffness";
}

// Two unequal sticking spheres in shear (drag and squeeze lubrication only): the friction
// torques a_i n x f_t turn the smaller sphere faster, so the pair rolls on itself; a rolling
// spring that holds (mu_r large) stops that rolling, and the doublet turns as one body.
TEST(Rolling, RollingResistanceMakesAStickingUnequalDoubletTurnAsOneBody)
{
    const double ai = 1.0, aj = 1.4;
    const Vec3 n = Vec3(1, -1, 0).normalized(), c(15, 15, 15);   // along the compression: the pair stays pressed
    const auto relative_rolling = [&](double mu_r) {
        auto scene = test_support::reference_scene(FlowType::shear, 0.05);
        scene.physics.repulsion = false;
        scene.physics.lubrication = model::LubricationModel::normal;
        scene.physics.mu_static = scene.physics.mu_dynamic = 10;
        scene.physics.mu_rolling = mu_r;
        scene.numerics.contact_integrator = model::ContactIntegrator::implicit_springs;
        scene.numerics.fixed_dt = 1e-3;
        auto sim = test_support::make_simulation(scene, two_spheres(c, ai, c + (ai + aj - 1e-4) * n, aj));
        auto& w = sim->world;
        w.integrator.next_stop = 1e300;
        double worst = 0, spin = 0;
        for (int k = 0; k < 400; ++k) {
            sim->program->step(w);
            EXPECT_EQ(w.pairs.contact.at(0), 1);
            EXPECT_EQ(w.pairs.sliding.at(0), 0);
            if (k < 200) continue;   // past the springs' winding
            const Vec3 m = w.pairs.normal.col(0);
            const Vec3 d = w.particles.omega_na.col(1) - w.particles.omega_na.col(0);
            worst = std::max(worst, (d - m.dot(d) * m).norm());
            spin = std::max(spin, (w.flow.omega_inf + w.particles.omega_na.col(0)).norm());
        }
        if (mu_r > 0) EXPECT_EQ(w.rolling.rolling_at_limit.at(0), 0);
        return worst / spin;
    };
    const double free = relative_rolling(0), held = relative_rolling(10);
    EXPECT_GT(free, 0.05) << "without rolling resistance the pair rolls on itself";
    EXPECT_LT(held, 1e-2 * free);
    RecordProperty("relative_rolling", std::to_string(free) + " " + std::to_string(held));
}
