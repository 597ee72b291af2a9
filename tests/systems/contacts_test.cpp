// contacts_test.cpp: contact mechanics of physics.md 5 through the step program and through
// the pair-update and contact systems directly: the relaxation of an overlap (13.8) under
// explicit Euler (exact per-step factor) and predictor-corrector (Heun factor, O(dt^2) from
// the exponential); Coulomb saturation (13.9) with static and dynamic friction; the spring in
// the tangent plane while the normal turns; no tangential spring without friction; the life
// cycle (created at h <= 0 with xi = 0, removed at h > 0); spring forces and torques in the
// contact load; the closed form of the dashpot's affine part (5.3); the critical-load law (5.5).
#include "engine/model/cell_geometry.hpp"
#include "systems/contacts.hpp"
#include "systems/integrate.hpp"
#include "systems/lubrication.hpp"
#include "systems/pair_update.hpp"
#include "engine/model/resistance_functions.hpp"
#include "tests/support/reference_world.hpp"

#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using test_support::sci;

using model::FlowType;
using Vec3 = Eigen::Vector3d;

using test_support::flow_name;

using test_support::two_spheres;

// kn = 1e4, kt = 5e3, t_c = 1e-3 (hydrodynamic units), no repulsion.
io::Scene contact_scene(FlowType flow)
{
    auto s = test_support::reference_scene(flow, 0.05);
    s.physics.repulsion = false;
    return s;
}

double overlap(const components::World& w)
{
    const Vec3 d = w.particles.position.col(1) - w.particles.position.col(0);
    return w.particles.radius[0] + w.particles.radius[1] - model::minimum_image(w.cell, d).r.norm();
}

// Overlaps delta_k after each of `steps` fixed steps of two equal spheres on the vorticity /
// neutral axis (no imposed relative motion: L e_z = 0, E e_z = 0, Omega_inf x e_z = 0).
std::vector<double> relaxation(FlowType flow, model::Integrator integrator, double dt, int steps, double cohesion = 0)
{
    auto scene = contact_scene(flow);
    scene.physics.cohesion = cohesion;
    scene.numerics.integrator = integrator;
    scene.numerics.fixed_dt = dt;
    auto sim = test_support::make_simulation(scene, two_spheres({15, 15, 15}, 1.0, {15, 15, 16.99}, 1.0));
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;
    std::vector<double> delta{overlap(w)};
    for (int k = 0; k < steps; ++k) {
        sim->program->step(w);
        EXPECT_EQ(w.pairs.contact.at(0), 1);
        delta.push_back(overlap(w));
    }
    return delta;
}

// A world of two touching spheres for driving the pair update and the contact system by hand:
// the flow is switched off (so the dashpot has no affine part) after initialisation.
struct Bench {
    io::Scene scene;
    std::unique_ptr<test_support::Simulation> sim;
    model::ContactLaw law;
    systems::Contacts contacts;
    systems::StepControl control;

    Bench(const Vec3& xi, double ai, const Vec3& xj, double aj, double mu_s, double mu_d, double dt)
    {
        scene = contact_scene(FlowType::shear);
        scene.physics.mu_static = mu_s;
        scene.physics.mu_dynamic = mu_d;
        sim = test_support::make_simulation(scene, two_spheres(xi, ai, xj, aj));
        auto& w = sim->world;
        w.flow.grad_u.setZero();
        w.flow.strain_rate.setZero();
        w.flow.omega_inf.setZero();
        w.integrator.next_stop = 1e300;
        law.contacts = true;
        law.friction = mu_s > 0;
        law.kn = *scene.physics.kn;
        law.kt = *scene.physics.kt;
        law.mu_static = mu_s;
        law.mu_dynamic = mu_d;
        contacts.law = law;
        contacts.dashpot = io::make_lubrication_law(scene.physics, law.kn);
        control.fixed_dt = dt;
    }

    components::World& world() { return sim->world; }

    // One explicit spring update (8.4) with prescribed non-affine velocities, then the loads.
    void step(const Vec3& ui, const Vec3& oi, const Vec3& uj, const Vec3& oj)
    {
        auto& w = world();
        w.particles.velocity_na.col(0) = ui;
        w.particles.velocity_na.col(1) = uj;
        w.particles.omega_na.col(0) = oi;
        w.particles.omega_na.col(1) = oj;
        systems::StepStart{control}(w);
        systems::PairUpdate{systems::PairStage::euler, scene.physics.lub_max_gap, law}(w);
        contacts(w);
    }
};

Vec3 slip(const Vec3& n, const Vec3& ui, const Vec3& oi, double ai, const Vec3& uj, const Vec3& oj, double aj)
{
    const Vec3 v = uj - ui - (ai * oi + aj * oj).cross(n);
    return v - n.dot(v) * n;
}

}  // namespace

TEST(Contacts, OverlapShrinksByOneMinusDtOverTauPerExplicitEulerStep)
{
    // tau = t_c + 1/(2 kn) in hydrodynamic units (13.8).
    const double tau = 1e-3 + 1.0 / (2 * 1e4), dt = 1e-5;
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        const auto delta = relaxation(flow, model::Integrator::euler, dt, 20);
        EXPECT_NEAR(delta[0], 0.01, 1e-12);
        double worst = 0;
        for (std::size_t k = 1; k < delta.size(); ++k)
            worst = std::max(worst, std::abs(delta[k] / delta[k - 1] / (1 - dt / tau) - 1));
        EXPECT_LT(worst, 1e-9);
        RecordProperty(std::string("euler_worst_relative_") + flow_name(flow), sci(worst));
    }
}

TEST(Contacts, OverlapFollowsTheHeunFactorAndTheExponentialToSecondOrderWithPredictorCorrector)
{
    const double tau = 1e-3 + 1.0 / (2 * 1e4);
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        double error[2];
        for (int level = 0; level < 2; ++level) {
            const double dt = 2e-5 / (1 << level);
            const int steps = static_cast<int>(std::lround(tau / dt * 1.5));
            const auto delta = relaxation(flow, model::Integrator::predictor_corrector, dt, steps);
            const double x = dt / tau;
            double worst = 0;
            for (std::size_t k = 1; k < delta.size(); ++k)
                worst = std::max(worst, std::abs(delta[k] / delta[k - 1] / (1 - x + x * x / 2) - 1));
            EXPECT_LT(worst, 1e-9);
            const double t = steps * dt;
            error[level] = delta.back() / delta[0] / std::exp(-t / tau) - 1;
            // Global relative error of Heun for d delta/dt = -delta/tau: (t/tau) x^2 / 6.
            EXPECT_NEAR(error[level], t / tau * x * x / 6, 0.05 * t / tau * x * x / 6);
        }
        EXPECT_NEAR(error[0] / error[1], 4.0, 0.1);
        RecordProperty(std::string("pc_error_") + flow_name(flow), sci(error[0]) + " " + sci(error[1]));
    }
}

TEST(Contacts, ConstantSlipSaturatesAtTheStaticThenTheDynamicCoulombLimit)
{
    const double ai = 1.0, aj = 1.4, abar = 1.2, kn = 1e4, kt = 5e3, dt = 1e-3;
    const Vec3 n = Vec3(1, 2, 2) / 3.0;
    const double r = (2 - 0.01) * abar;   // h = -0.01
    const Vec3 xi0(15, 15, 15);
    const Vec3 ui(0.1, -0.2, 0.3), uj(0.4, 0.1, -0.1), oi(0.2, 0.0, -0.1), oj(0.0, 0.3, 0.1);
    for (const double mu_d : {1.0, 0.5}) {
        SCOPED_TRACE("mu_s 1, mu_d " + std::to_string(mu_d));
        Bench bench(xi0, ai, xi0 + r * n, aj, 1.0, mu_d, dt);
        auto& w = bench.world();
        ASSERT_EQ(w.pairs.size(), 1u);
        ASSERT_EQ(w.pairs.contact[0], 1);
        EXPECT_EQ(w.pairs.xi.col(0).cwiseAbs().maxCoeff(), 0.0);
        const double h = w.pairs.gap[0];
        EXPECT_NEAR(h, -0.01, 1e-13);
        const double fn = kn * abar * abar * (-h);
        const Vec3 v = slip(n, ui, oi, ai, uj, oj, aj);
        ASSERT_GT(v.norm(), 0.1);

        int first_sliding = -1;
        for (int k = 1; k <= 120; ++k) {
            bench.step(ui, oi, uj, oj);
            SCOPED_TRACE("step " + std::to_string(k));
            const Vec3 xi = w.pairs.xi.col(0);
            const Vec3 ft = kt * abar * xi;
            EXPECT_LE(std::abs(xi.dot(n)), 1e-15 * xi.norm());
            EXPECT_NEAR(w.interactions.spring_normal[0], fn, 1e-12 * fn);

            // Spring forces and torques in the contact load (no flow, so no dashpot part).
            const auto load = w.interactions.load_contact.col(0);
            const double scale = fn;
            EXPECT_LE((load.segment<3>(0) - (-fn * n + ft)).cwiseAbs().maxCoeff(), 1e-13 * scale);
            EXPECT_LE((load.segment<3>(6) - (fn * n - ft)).cwiseAbs().maxCoeff(), 1e-13 * scale);
            EXPECT_LE((load.segment<3>(3) - ai * n.cross(ft)).cwiseAbs().maxCoeff(), 1e-13 * scale);
            EXPECT_LE((load.segment<3>(9) - aj * n.cross(ft)).cwiseAbs().maxCoeff(), 1e-13 * scale);

            const bool beyond_static = kt * abar * k * v.norm() * dt > 1.0 * fn;
            if (first_sliding < 0 && !beyond_static) {
                // Sticking: xi = k v dt.
                EXPECT_EQ(w.pairs.sliding[0], 0);
                EXPECT_LE((xi - k * dt * v).norm(), 1e-12 * k * dt * v.norm());
            } else {
                if (first_sliding < 0) first_sliding = k;
                // Sliding from the first step beyond mu_s f_n on: |f_t| = mu_d f_n along the slip.
                EXPECT_EQ(w.pairs.sliding[0], 1);
                EXPECT_NEAR(ft.norm(), mu_d * fn, 1e-12 * fn);
                EXPECT_LE((xi.normalized() - v.normalized()).norm(), 1e-12);
            }
        }
        EXPECT_GT(first_sliding, 10);
        EXPECT_LT(first_sliding, 100);
    }
}

// mu_d < mu_s is a memory, not only a force level: a contact that slid and then stopped holds its
// spring at mu_d f_n and sticks; driven again it must climb back to mu_s f_n before it slides,
// which takes (mu_s - mu_d) f_n / (kt abar |v| dt) steps; with mu_d = mu_s it slides at once.
TEST(Contacts, AfterAStopASlidContactSticksUntilTheStaticLimitAgain)
{
    const double ai = 1.0, aj = 1.4, abar = 1.2, kn = 1e4, kt = 5e3, dt = 1e-3;
    const Vec3 n = Vec3(1, 2, 2) / 3.0;
    const double r = (2 - 0.01) * abar;
    const Vec3 xi0(15, 15, 15), zero = Vec3::Zero();
    const Vec3 ui(0.1, -0.2, 0.3), uj(0.4, 0.1, -0.1), oi(0.2, 0.0, -0.1), oj(0.0, 0.3, 0.1);
    for (const double mu_d : {0.5, 1.0}) {
        SCOPED_TRACE("mu_s 1, mu_d " + std::to_string(mu_d));
        Bench bench(xi0, ai, xi0 + r * n, aj, 1.0, mu_d, dt);
        auto& w = bench.world();
        const double fn = kn * abar * abar * 0.01;
        const Vec3 v = slip(n, ui, oi, ai, uj, oj, aj);
        int k = 0;
        while (w.pairs.sliding[0] == 0 && k < 200) {
            bench.step(ui, oi, uj, oj);
            ++k;
        }
        ASSERT_EQ(w.pairs.sliding[0], 1) << "slides once past mu_s f_n";
        for (int rest = 0; rest < 5; ++rest) bench.step(zero, zero, zero, zero);
        EXPECT_EQ(w.pairs.sliding[0], 0) << "at rest the spring holds";
        EXPECT_NEAR(kt * abar * w.pairs.xi.col(0).norm(), mu_d * fn, 1e-12 * fn) << "at the dynamic level";
        int again = 0;
        while (w.pairs.sliding[0] == 0 && again < 200) {
            bench.step(ui, oi, uj, oj);
            ++again;
        }
        // The spring grows by kt abar |v| dt per step from mu_d f_n; it slides at the first step past mu_s f_n.
        const int expected = static_cast<int>(std::floor((1.0 - mu_d) * fn / (kt * abar * v.norm() * dt))) + 1;
        EXPECT_EQ(again, expected);
        EXPECT_NEAR(kt * abar * w.pairs.xi.col(0).norm(), mu_d * fn, 1e-12 * fn);
    }
}

TEST(Contacts, SpringStaysInTheTangentPlaneAndWithinTheCoulombLimitWhileTheNormalTurns)
{
    const double ai = 1.0, aj = 1.4, abar = 1.2, kn = 1e4, kt = 5e3, dt = 1e-3;
    const double r = (2 - 0.008) * abar;
    const Vec3 xi0(15, 15, 15);
    const Vec3 axis = Vec3(1, -1, 0.5).normalized();
    const Vec3 n0 = Vec3(1, 1, 0).normalized();   // perpendicular to the axis
    const Vec3 ui = Vec3::Zero(), oi = Vec3::Zero(), oj(0.3, -0.2, 0.1);
    for (const double mu_d : {1.0, 0.5}) {
        SCOPED_TRACE("mu_d " + std::to_string(mu_d));
        Bench bench(xi0, ai, xi0 + r * n0, aj, 1.0, mu_d, dt);
        auto& w = bench.world();
        const double fn = kn * abar * abar * 0.008;
        int sliding_steps = 0;
        for (int k = 1; k <= 200; ++k) {
            // j orbits i about `axis` at 2 rad per unit time at fixed overlap.
            const Vec3 n = Eigen::AngleAxisd(2.0 * k * dt, axis) * n0;
            const Vec3 uj = 2.0 * r * axis.cross(n) + Vec3(0.05, 0.02, -0.03);
            w.particles.position.col(1) = xi0 + r * n;
            bench.step(ui, oi, uj, oj);
            SCOPED_TRACE("step " + std::to_string(k));
            ASSERT_EQ(w.pairs.contact[0], 1);
            const Vec3 xi = w.pairs.xi.col(0);
            const Vec3 nn = w.pairs.normal.col(0);
            EXPECT_LE((nn - n).norm(), 1e-14);
            EXPECT_LE(std::abs(xi.dot(nn)), 1e-15 * std::max(xi.norm(), 1e-300));
            EXPECT_NEAR(w.interactions.spring_normal[0], fn, 1e-10 * fn);
            const double ft = kt * abar * xi.norm();
            const bool sliding = w.pairs.sliding[0] != 0;
            sliding_steps += sliding;
            if (sliding)
                EXPECT_NEAR(ft, mu_d * fn, 1e-10 * fn);
            else
                EXPECT_LE(ft, 1.0 * fn * (1 + 1e-12));   // mu_s = 1
        }
        EXPECT_GT(sliding_steps, 50);
    }
}

TEST(Contacts, WithoutFrictionNoTangentialSpringExists)
{
    // A compressed, sliding pair in shear: n between the compression axis and the gradient axis.
    const Vec3 n = Vec3(-1, 1.3, 0.2).normalized();
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto scene = contact_scene(flow);
        scene.physics.mu_static = scene.physics.mu_dynamic = 0;
        scene.numerics.fixed_dt = 1e-4;
        auto frictionless = test_support::make_simulation(scene, two_spheres({15, 15, 15}, 1.0, Vec3(15, 15, 15) + 2.39 * n, 1.4));
        scene.physics.mu_static = scene.physics.mu_dynamic = 1;
        auto frictional = test_support::make_simulation(scene, two_spheres({15, 15, 15}, 1.0, Vec3(15, 15, 15) + 2.39 * n, 1.4));
        for (auto* sim : {frictionless.get(), frictional.get()}) {
            sim->world.integrator.next_stop = 1e300;
            for (int k = 0; k < 10; ++k) sim->program->step(sim->world);
            sim->program->evaluate(sim->world);
            ASSERT_EQ(sim->world.pairs.contact[0], 1);
        }
        const auto& w = frictionless->world;
        const Vec3 nn = w.pairs.normal.col(0);
        EXPECT_EQ(w.pairs.xi.col(0).cwiseAbs().maxCoeff(), 0.0);
        EXPECT_EQ(w.pairs.sliding[0], 0);
        const Vec3 spring = w.interactions.spring_force_i.col(0);
        EXPECT_LE((spring + w.interactions.spring_normal[0] * nn).norm(), 1e-14 * spring.norm());
        // The frictional twin does build a spring under the same driving.
        EXPECT_GT(frictional->world.pairs.xi.col(0).norm(), 1e-6);
    }
}

TEST(Contacts, ContactIsCreatedAtZeroGapWithZeroSpringAndRemovedAtPositiveGap)
{
    const double dt = 1e-3;
    // h = 2/1 - 2 = 0 exactly.
    Bench bench({16, 16, 16}, 1.0, {18, 16, 16}, 1.0, 1.0, 1.0, dt);
    auto& w = bench.world();
    ASSERT_EQ(w.pairs.size(), 1u);
    EXPECT_EQ(w.pairs.gap[0], 0.0);
    EXPECT_EQ(w.pairs.contact[0], 1);
    EXPECT_EQ(w.pairs.xi.col(0).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(w.interactions.spring_normal[0], 0.0);

    const Vec3 zero = Vec3::Zero(), uj(0, 0.5, 0);
    // Compressed and sliding: the spring grows.
    w.particles.position.col(1) = Vec3(17.99, 16, 16);
    for (int k = 0; k < 3; ++k) bench.step(zero, zero, uj, zero);
    ASSERT_EQ(w.pairs.contact[0], 1);
    EXPECT_NEAR(w.pairs.xi(1, 0), 3 * 0.5 * dt, 1e-15);

    // Separated by 1e-9: no contact, no spring, no contact load.
    w.particles.position.col(1) = Vec3(18 + 1e-9, 16, 16);
    bench.step(zero, zero, uj, zero);
    EXPECT_GT(w.pairs.gap[0], 0.0);
    EXPECT_EQ(w.pairs.contact[0], 0);
    EXPECT_EQ(w.pairs.sliding[0], 0);
    EXPECT_EQ(w.pairs.xi.col(0).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(w.interactions.load_contact.col(0).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(w.pairs.tracked[0], 1);

    // Touching again: a new contact starts from xi = 0 although the pair slides, then grows.
    w.particles.position.col(1) = Vec3(17.99, 16, 16);
    bench.step(zero, zero, uj, zero);
    EXPECT_EQ(w.pairs.contact[0], 1);
    EXPECT_EQ(w.pairs.xi.col(0).cwiseAbs().maxCoeff(), 0.0);
    bench.step(zero, zero, uj, zero);
    EXPECT_NEAR(w.pairs.xi(1, 0), 0.5 * dt, 1e-15);
}

TEST(Contacts, DashpotAffineForceAndTorquesMatchTheClosedFormOfSection5_3)
{
    using namespace model::resistance;
    const double ai = 1.0, aj = 1.4, kn = 1e4, tc = 1e-3, delta = 1e-3;
    const double zc = 4 * kn * tc, lc = std::log(1 / delta), beta = aj / ai;
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        const Vec3 n0 = Vec3(0.3, -0.8, 0.52).normalized();
        auto sim = test_support::make_simulation(contact_scene(flow),
                                                 two_spheres({15, 15, 15}, ai, Vec3(15, 15, 15) + 2.385 * n0, aj));
        const auto& w = sim->world;
        ASSERT_EQ(w.pairs.contact[0], 1);
        const Vec3 n = w.pairs.normal.col(0);
        const double r = w.pairs.distance[0];
        const Eigen::Matrix3d& e = w.flow.strain_rate;
        const Vec3& om = w.flow.omega_inf;
        const Eigen::Matrix3d q = Eigen::Matrix3d::Identity() - n * n.transpose();
        const Vec3 v = r * e * n + (r - ai - aj) * om.cross(n);
        const Vec3 wv = r * n.cross(e * n) + (r - ai - aj) * q * om;
        const Vec3 f_aff = ai * (zc * g_xa(beta) * r * n.dot(e * n) * n + lc * g_ya(beta) * q * v);
        const double yb_ij = -2.0 / 3.0 * ai * ai * g_yb(beta), yb_jj = -2.0 / 3.0 * aj * aj * g_yb(1 / beta);
        const Vec3 t_i = lc * yb_ij * wv, t_j = lc * yb_jj * wv;

        const double fn = w.interactions.spring_normal[0];
        EXPECT_NEAR(fn, kn * 1.44 * (-w.pairs.gap[0]), 1e-9 * fn);
        const auto load = w.interactions.load_contact.col(0);
        const double scale = f_aff.norm();
        ASSERT_GT(scale, 1.0);
        EXPECT_LE((load.segment<3>(0) + fn * n - f_aff).norm(), 1e-12 * scale);
        EXPECT_LE((load.segment<3>(6) - fn * n + f_aff).norm(), 1e-12 * scale);
        EXPECT_LE((load.segment<3>(3) - t_i).norm(), 1e-12 * scale);
        EXPECT_LE((load.segment<3>(9) - t_j).norm(), 1e-12 * scale);
    }
}

// The critical-load law of physics.md 5.5 on the doublet of the Coulomb test above (f_n = 144
// at h = -0.01): with F_CL above f_n the contact is frictionless at every step (no spring, no
// tangential load or torque, counted with the sliding ones); with F_CL = 100 below it the spring
// sticks at k v dt and slides from the first step beyond mu_s (f_n - F_CL), held at
// mu_d (f_n - F_CL); with infinite mu it sticks however far it is driven.  F_CL / F_H is
// critical_load / rate.
namespace {

struct CriticalLoadRun {
    double fn = 0;
    std::vector<Vec3> xi, ft_load, torque_i;
    std::vector<int> sliding;
};

CriticalLoadRun drive_critical_load(model::FrictionLaw friction, double critical_force, double mu_s, double mu_d,
                                    int steps, double overlap = 0.01)
{
    const double ai = 1.0, aj = 1.4, abar = 1.2, dt = 1e-3;
    const Vec3 n = Vec3(1, 2, 2) / 3.0;
    const Vec3 x0(15, 15, 15);
    Bench bench(x0, ai, x0 + (2 - overlap) * abar * n, aj, mu_s, mu_d, dt);
    auto& w = bench.world();
    bench.law.friction = true;
    bench.law.friction_law = friction;
    // In the rate's force unit: the critical load, or the bound of the bounded law.
    (friction == model::FrictionLaw::bounded ? bench.law.tangential_bound : bench.law.critical_load) =
        critical_force * w.control.rate;
    bench.contacts.law = bench.law;
    CriticalLoadRun out;
    out.fn = bench.law.kn * abar * abar * overlap;
    const Vec3 ui(0.1, -0.2, 0.3), uj(0.4, 0.1, -0.1), oi(0.2, 0.0, -0.1), oj(0.0, 0.3, 0.1);
    for (int k = 0; k < steps; ++k) {
        bench.step(ui, oi, uj, oj);
        out.xi.push_back(w.pairs.xi.col(0));
        const auto load = w.interactions.load_contact.col(0);
        out.ft_load.push_back(load.segment<3>(0) + out.fn * w.pairs.normal.col(0));
        out.torque_i.push_back(load.segment<3>(3));
        out.sliding.push_back(w.pairs.sliding[0]);
    }
    return out;
}

}  // namespace

TEST(Contacts, BelowTheCriticalLoadAContactIsFrictionless)
{
    for (const auto law : {model::FrictionLaw::critical_load, model::FrictionLaw::critical_load_infinite_mu}) {
        const auto run = drive_critical_load(law, 200.0, 1.0, 1.0, 40);
        ASSERT_LT(run.fn, 200.0);
        for (std::size_t k = 0; k < run.xi.size(); ++k) {
            SCOPED_TRACE("step " + std::to_string(k + 1));
            EXPECT_EQ(run.xi[k].norm(), 0.0);
            EXPECT_EQ(run.sliding[k], 1);
            EXPECT_LE(run.ft_load[k].norm(), 1e-12 * run.fn);
            EXPECT_LE(run.torque_i[k].norm(), 1e-12 * run.fn);
        }
    }
}

TEST(Contacts, AboveTheCriticalLoadTheLimitIsMuTimesTheExcessLoad)
{
    const double critical = 100.0, kt = 5e3, abar = 1.2;
    for (const double mu_d : {1.0, 0.5}) {
        SCOPED_TRACE("mu_d " + std::to_string(mu_d));
        const auto run = drive_critical_load(model::FrictionLaw::critical_load, critical, 1.0, mu_d, 120);
        const double excess = run.fn - critical;
        ASSERT_GT(excess, 0.0);
        int first_sliding = -1;
        for (std::size_t k = 0; k < run.xi.size(); ++k) {
            SCOPED_TRACE("step " + std::to_string(k + 1));
            const double ft = kt * abar * run.xi[k].norm();
            EXPECT_NEAR(run.ft_load[k].norm(), ft, 1e-12 * run.fn);
            if (first_sliding < 0 && kt * abar * run.xi[0].norm() * static_cast<double>(k + 1) <= 1.0 * excess) {
                EXPECT_EQ(run.sliding[k], 0);
                EXPECT_LE((run.xi[k] - static_cast<double>(k + 1) * run.xi[0]).norm(), 1e-12 * run.xi[k].norm());
            } else {
                if (first_sliding < 0) first_sliding = static_cast<int>(k);
                EXPECT_EQ(run.sliding[k], 1);
                EXPECT_NEAR(ft, mu_d * excess, 1e-12 * run.fn);
            }
        }
        // It slides well before the Coulomb limit mu_s f_n would let it: f_n / (f_n - F_CL) times sooner.
        EXPECT_GT(first_sliding, 2);
        EXPECT_LT(kt * abar * run.xi[0].norm() * (first_sliding + 1), 1.0 * run.fn);
    }
}

TEST(Contacts, AboveTheCriticalLoadWithInfiniteMuAContactNeverSlides)
{
    const auto run = drive_critical_load(model::FrictionLaw::critical_load_infinite_mu, 100.0, 1.0, 1.0, 400);
    const double kt = 5e3, abar = 1.2;
    EXPECT_GT(kt * abar * run.xi.back().norm(), 2 * run.fn);   // far beyond the Coulomb limit mu f_n
    for (std::size_t k = 0; k < run.xi.size(); ++k) {
        EXPECT_EQ(run.sliding[k], 0);
        EXPECT_LE((run.xi[k] - static_cast<double>(k + 1) * run.xi[0]).norm(), 1e-12 * run.xi[k].norm());
    }
}

TEST(Contacts, TheCriticalLoadLawTendsToCoulombBitwiseAsTheLoadVanishes)
{
    const auto coulomb = drive_critical_load(model::FrictionLaw::coulomb, 0.0, 1.0, 0.5, 120);
    const auto vanishing = drive_critical_load(model::FrictionLaw::critical_load, 1e-300, 1.0, 0.5, 120);
    ASSERT_TRUE(std::count(coulomb.sliding.begin(), coulomb.sliding.end(), 1) > 10);
    for (std::size_t k = 0; k < coulomb.xi.size(); ++k) {
        EXPECT_EQ(coulomb.xi[k], vanishing.xi[k]);
        EXPECT_EQ(coulomb.sliding[k], vanishing.sliding[k]);
    }
}

// The bounded law (physics.md 5.6): the same cap F_t,max = 30 at two normal loads (f_n 144 and
// 288), with mu out of play; below it the spring sticks at k v dt.
TEST(Contacts, ABoundedTangentialForceHoldsItsCapWhateverTheNormalLoad)
{
    const double cap = 30.0, kt = 5e3, abar = 1.2;
    for (const double overlap : {0.01, 0.02}) {
        SCOPED_TRACE("overlap " + std::to_string(overlap));
        const auto run = drive_critical_load(model::FrictionLaw::bounded, cap, 0.05, 0.05, 120, overlap);
        ASSERT_GT(0.05 * run.fn, 0.0);
        bool slid = false;
        for (std::size_t k = 0; k < run.xi.size(); ++k) {
            SCOPED_TRACE("step " + std::to_string(k + 1));
            const double ft = kt * abar * run.xi[k].norm();
            if (!slid && kt * abar * run.xi[0].norm() * static_cast<double>(k + 1) <= cap) {
                EXPECT_EQ(run.sliding[k], 0);
            } else {
                slid = true;
                EXPECT_EQ(run.sliding[k], 1);
                EXPECT_NEAR(ft, cap, 1e-12 * cap);
            }
        }
        EXPECT_TRUE(slid);
    }
}

// Cohesion (physics.md 5.7): the adhesive force F_c pulls the doublet of 13.8 to the overlap at
// which the normal spring balances it, delta_eq = F_c / kn (equal spheres, F_c / F_H =
// cohesion / rate), and the distance to it shrinks by the same Euler factor 1 - dt / tau; the
// contact never opens.
TEST(Contacts, CohesionHoldsTheDoubletAtTheOverlapWhereTheSpringBalancesIt)
{
    const double kn = 1e4, rate = 0.05, tau = 1e-3 + 1.0 / (2 * kn), dt = 1e-5;
    for (const double f_c : {50.0, 300.0}) {   // delta_eq 0.005 below the start, 0.03 above it
        SCOPED_TRACE("F_c " + std::to_string(f_c));
        const double equilibrium = f_c / kn;
        const auto delta = relaxation(FlowType::shear, model::Integrator::euler, dt, 20, f_c * rate);
        double worst = 0;
        for (std::size_t k = 1; k < delta.size(); ++k)
            worst = std::max(worst, std::abs((delta[k] - equilibrium) / (delta[k - 1] - equilibrium) / (1 - dt / tau) - 1));
        EXPECT_LT(worst, 1e-8);
        const auto settled = relaxation(FlowType::shear, model::Integrator::euler, 2e-4, 400, f_c * rate);
        EXPECT_NEAR(settled.back(), equilibrium, 1e-9);
    }
}
