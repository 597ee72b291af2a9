// isolated_sphere_test.cpp: known answers 13.1 and 13.2 of physics.md: an isolated sphere
// moves with the imposed flow (dU = dOmega = 0, zero force, Omega = Omega_inf), a load on a
// sphere without partners moves it at F/(c_sd a) and T/(c_sd 4/3 a^3) (4.1), and a few
// non-interacting spheres give the Newtonian stress 2 eta0 D (kappa = 2 eta0,
// lambda0 = lambda3 = p = phi = 0, eta = eta0, eta_E = 4 eta0, Trouton ratio 4) and move
// affinely under the predictor-corrector.
#include "engine/model/cell_geometry.hpp"
#include "engine/model/units.hpp"
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using model::FlowType;
using Vec3 = Eigen::Vector3d;

const char* flow_name(FlowType f) { return f == FlowType::shear ? "shear" : "extension"; }

io::Configuration spheres(const std::vector<Vec3>& x, const std::vector<double>& a)
{
    io::Configuration c;
    c.lx = c.ly = c.lz = 30;
    c.position.resize(3, static_cast<Eigen::Index>(x.size()));
    c.radius.resize(static_cast<Eigen::Index>(a.size()));
    for (std::size_t k = 0; k < x.size(); ++k) {
        c.position.col(static_cast<Eigen::Index>(k)) = x[k];
        c.radius[static_cast<Eigen::Index>(k)] = a[k];
    }
    return c;
}

// Eight spheres (radii 1 and 1.4) on a cubic grid of spacing 8: no pair within range.
io::Configuration far_apart()
{
    std::vector<Vec3> x;
    std::vector<double> a;
    for (int p = 0; p < 2; ++p)
        for (int q = 0; q < 2; ++q)
            for (int s = 0; s < 2; ++s) {
                x.emplace_back(11 + 8 * p, 11 + 8 * q, 11 + 8 * s);
                a.push_back((p + q + s) % 2 ? 1.4 : 1.0);
            }
    return spheres(x, a);
}

void expect_solvent_stress(const components::World& w)
{
    const Eigen::Matrix3d solvent = 2.0 * w.flow.strain_rate / (6.0 * model::pi);
    EXPECT_LE((w.stress.total() - solvent).cwiseAbs().maxCoeff(), 1e-16);
    EXPECT_EQ(w.stress.contact.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(w.stress.repulsive.cwiseAbs().maxCoeff(), 0.0);
    const auto r = model::response_functions(model::stress_in_eta0_epsdot(w.stress.total()), w.flow);
    EXPECT_NEAR(r.kappa, 2.0, 1e-13);
    EXPECT_NEAR(r.lambda0, 0.0, 1e-13);
    EXPECT_NEAR(r.lambda3, 0.0, 1e-13);
    EXPECT_NEAR(r.pressure, 0.0, 1e-13);
    EXPECT_NEAR(r.angle, 0.0, 1e-13);
}

}  // namespace

TEST(IsolatedSphere, MovesWithTheImposedFlowUnderZeroForceAndGivesTheSolventStress)
{
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        for (const double a : {1.0, 1.4}) {
            SCOPED_TRACE(std::string(flow_name(flow)) + " radius " + std::to_string(a));
            auto sim = test_support::make_simulation(test_support::reference_scene(flow, 0.05), spheres({{12, 17, 14}}, {a}));
            auto& w = sim->world;
            sim->program->evaluate(w);
            EXPECT_EQ(w.pairs.size(), 0u);
            EXPECT_EQ(w.particles.velocity_na.cwiseAbs().maxCoeff(), 0.0);
            EXPECT_EQ(w.particles.omega_na.cwiseAbs().maxCoeff(), 0.0);
            EXPECT_EQ(w.linear.rhs.cwiseAbs().maxCoeff(), 0.0);
            // Zero hydrodynamic force and torque: -R dV + b = 0.
            const Eigen::VectorXd dv = w.linear.solution.rowwise().sum();
            EXPECT_EQ((systems::symmetric_multiply(w.linear, dv) - w.linear.rhs.rowwise().sum()).cwiseAbs().maxCoeff(), 0.0);
            // Omega = Omega_inf = curl(u)/2: -gamma_dot/2 e_z in shear, 0 in extension.
            const Vec3 omega_expected = flow == FlowType::shear ? Vec3(0, 0, -0.5) : Vec3::Zero();
            EXPECT_LE((w.flow.omega_inf - omega_expected).norm(), 1e-15);
            const Eigen::Matrix3d& l = w.flow.grad_u;
            const Vec3 curl(l(2, 1) - l(1, 2), l(0, 2) - l(2, 0), l(1, 0) - l(0, 1));
            EXPECT_LE((w.flow.omega_inf - 0.5 * curl).norm(), 1e-15);
            if (flow == FlowType::shear) {
                // U = gamma_dot y e_x.
                const Vec3 x = w.particles.position.col(0);
                EXPECT_LE((l * x - Vec3(x.y(), 0, 0)).norm(), 1e-15 * x.norm());
            }
            expect_solvent_stress(w);

            // Steps keep it affine: dU stays zero.
            w.integrator.next_stop = 1e300;
            for (int k = 0; k < 3; ++k) sim->program->step(w);
            EXPECT_EQ(w.particles.velocity_na.cwiseAbs().maxCoeff(), 0.0);
        }
    }
}

TEST(IsolatedSphere, LoadOnASphereWithoutPartnersMovesItAtLoadOverStokesDrag)
{
    // Two spheres listed as a pair but beyond the tracking range (r = 3.2 > r_c = 3.0): no
    // lubrication, contact or repulsion; loads written by hand into the pair's slots.
    const double ai = 1.0, aj = 1.4, drag = 0.7;
    const Vec3 n = Vec3(2, -1, 2) / 3.0;
    auto scene = test_support::reference_scene(FlowType::shear, 0.05);
    auto sim = test_support::make_simulation(scene, spheres({{15, 15, 15}, Vec3(15, 15, 15) + 3.2 * n}, {ai, aj}));
    auto& w = sim->world;
    ASSERT_EQ(w.pairs.size(), 1u);
    ASSERT_EQ(w.pairs.tracked[0], 0);
    EXPECT_EQ(w.interactions.block_ij[0].cwiseAbs().maxCoeff(), 0.0);
    const double f = 0.37;
    const Vec3 ti(0.1, -0.3, 0.25), tj(-0.2, 0.05, 0.4);
    w.interactions.repulsion[0] = f;   // force -f n on i, +f n on j
    w.interactions.load_contact.col(0).setZero();
    w.interactions.load_contact.col(0).segment<3>(3) = ti;
    w.interactions.load_contact.col(0).segment<3>(9) = tj;
    systems::SolveOptions options;
    options.drag = drag;
    systems::Solve solve(options);
    solve(w);
    const auto& u = w.particles.velocity_na;
    const auto& om = w.particles.omega_na;
    EXPECT_LE((u.col(0) - (-f * n) / (drag * ai)).norm(), 1e-15);
    EXPECT_LE((u.col(1) - (f * n) / (drag * aj)).norm(), 1e-15);
    EXPECT_LE((om.col(0) - ti / (drag * 4.0 / 3.0 * ai * ai * ai)).norm(), 1e-15);
    EXPECT_LE((om.col(1) - tj / (drag * 4.0 / 3.0 * aj * aj * aj)).norm(), 1e-15);
}

TEST(IsolatedSphere, NonInteractingSpheresGiveTheNewtonianResponseAndMoveAffinely)
{
    double kappa[2] = {0, 0};
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto scene = test_support::reference_scene(flow, 0.05);
        const double dt = 1e-3;
        scene.numerics.fixed_dt = dt;
        auto sim = test_support::make_simulation(scene, far_apart());
        auto& w = sim->world;
        sim->program->evaluate(w);
        for (std::size_t p = 0; p < w.pairs.size(); ++p) EXPECT_EQ(w.pairs.tracked[p], 0);
        EXPECT_EQ(w.particles.velocity_na.cwiseAbs().maxCoeff(), 0.0);
        expect_solvent_stress(w);
        const auto r = model::response_functions(model::stress_in_eta0_epsdot(w.stress.total()), w.flow);
        kappa[flow == FlowType::shear ? 0 : 1] = r.kappa;
        if (flow == FlowType::shear) {
            const auto sf = model::shear_functions(r);
            EXPECT_NEAR(sf.viscosity, 1.0, 1e-13);
            EXPECT_NEAR(sf.n1, 0.0, 1e-13);
            EXPECT_NEAR(sf.n2, 0.0, 1e-13);
        } else {
            EXPECT_NEAR(model::extensional_viscosity(r), 4.0, 1e-13);
        }

        // Twenty predictor-corrector steps: X <- (I + L dt + L^2 dt^2 / 2) X for a linear field.
        const Eigen::Matrix3Xd x0 = w.particles.position;
        const Eigen::Matrix3d& l = w.flow.grad_u;
        const Eigen::Matrix3d heun = Eigen::Matrix3d::Identity() + l * dt + l * l * dt * dt / 2;
        Eigen::Matrix3d map = Eigen::Matrix3d::Identity();
        w.integrator.next_stop = 1e300;
        for (int k = 0; k < 20; ++k) {
            sim->program->step(w);
            map = heun * map;
        }
        for (Eigen::Index q = 0; q < x0.cols(); ++q) {
            const Vec3 d = w.particles.position.col(q) - map * x0.col(q);
            EXPECT_LE(model::minimum_image(w.cell, d).r.norm(), 1e-12) << "particle " << q;
        }
        sim->program->evaluate(w);
        expect_solvent_stress(w);
    }
    EXPECT_NEAR(model::trouton_ratio(kappa[1], kappa[0]), 4.0, 1e-13);
}
