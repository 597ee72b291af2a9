// Time integration bookkeeping (physics.md 8): the step that reaches the Kraynik-Reinelt
// period lands on it exactly and remaps; clock, strain and cell stay consistent; the
// adaptive dt follows disp_max and the spring bound; output stops are reached exactly; Euler runs.
#include "engine/model/cell_geometry.hpp"
#include "engine/packing/packing.hpp"
#include "engine/simulation/world_setup.hpp"
#include "systems/contacts.hpp"
#include "systems/lubrication.hpp"
#include "engine/simulation/program.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

namespace {

struct Small {
    io::Scene scene;
    components::World world;
    std::unique_ptr<runtime::StepProgram> program;

    explicit Small(model::FlowType flow, std::optional<double> fixed_dt = std::nullopt,
                   model::Integrator integrator = model::Integrator::predictor_corrector,
                   std::optional<double> spring_dt_bound = 0.0,
                   model::ContactIntegrator springs = model::ContactIntegrator::implicit_springs)
    {
        scene.numerics.contact_integrator = springs;
        scene.flow = flow;
        scene.rate = 0.05;
        scene.numerics.fixed_dt = fixed_dt;
        scene.numerics.spring_dt_bound = spring_dt_bound;
        scene.numerics.dt_max = 0;   // the displacement rule alone
        scene.numerics.integrator = integrator;
        io::GeneratorSpec g;
        g.n = 50;
        g.phi = 0.3;
        g.aspect = {1, 1, 1};
        g.seed = 5;
        simulation::setup_world(world, scene, packing::generate_packing(g, 2.9));
        program = simulation::make_program(scene, world);
        program->initialise(world);
        world.integrator.next_stop = 1e300;
    }
};

TEST(Integrate, KraynikReineltStepLandsExactlyOnThePeriodAndRemaps)
{
    Small s(model::FlowType::extension, 0.013);
    const double period = 2 * model::kr_period_strain;   // in strain gamma = 2 eps
    double remap_time = -1;
    while (s.world.clock.time < 1.5 * period) {
        const auto remaps = s.world.cell.remaps;
        s.program->step(s.world);
        if (s.world.cell.remaps != remaps) remap_time = s.world.clock.time;
        // Cell strain is eps_dot (t - t_remap) at all times.
        const double since = s.world.clock.time - (remap_time < 0 ? 0.0 : remap_time);
        ASSERT_NEAR(s.world.cell.eps_since_remap, 0.5 * since, 1e-12);
    }
    EXPECT_EQ(s.world.cell.remaps, 1);
    EXPECT_NEAR(remap_time, period, 1e-12);
    // After the remap the basis is the initial one again: every particle inside it.
    for (Eigen::Index k = 0; k < s.world.particles.position.cols(); ++k) {
        const Eigen::Vector3d f = model::fractional(s.world.cell, s.world.particles.position.col(k));
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(f[a], 0.0);
            EXPECT_LT(f[a], 1.0);
        }
    }
}

// The remap changes the lattice, not the suspension: the stress of the state just after it
// differs from the state before by no more than one step's change elsewhere.  A remap that left
// a pair's image shift or the cell strain behind would change the minimum images and jump.
TEST(Integrate, StressIsContinuousAcrossAKraynikReineltRemap)
{
    Small s(model::FlowType::extension, 0.013);
    std::vector<Eigen::Matrix3d> stress;
    std::vector<std::int64_t> remaps;
    auto sample = [&] {
        s.program->evaluate(s.world);
        stress.push_back(s.world.stress.total());
        remaps.push_back(s.world.cell.remaps);
    };
    sample();
    while (s.world.cell.remaps == 0) {
        s.program->step(s.world);
        sample();
    }
    for (int k = 0; k < 3; ++k) {
        s.program->step(s.world);
        sample();
    }
    const std::size_t at = std::find(remaps.begin(), remaps.end(), 1) - remaps.begin();   // first state after it
    ASSERT_GE(at, 3u);
    double largest_elsewhere = 0;
    for (std::size_t k = at - 3; k + 1 < stress.size(); ++k)
        if (k + 1 != at) largest_elsewhere = std::max(largest_elsewhere, (stress[k + 1] - stress[k]).norm());
    const double across = (stress[at] - stress[at - 1]).norm();
    std::cout << "stress change across the remap " << across << ", largest of the steps around it "
              << largest_elsewhere << '\n';
    EXPECT_GT(largest_elsewhere, 0);
    EXPECT_LT(across, 2.0 * largest_elsewhere);
}

TEST(Integrate, AdaptiveStepFollowsDispMaxAndLandsOnTheNextStop)
{
    Small s(model::FlowType::shear);
    s.program->evaluate(s.world);
    const double max_u = s.world.particles.velocity_na.colwise().norm().maxCoeff();
    s.world.integrator.next_stop = 1.0;
    s.program->step(s.world);
    const double expected = std::min(1e-3 / std::max(max_u, s.world.pairs.max_slip_speed), 1e-3);
    EXPECT_NEAR(s.world.clock.dt, expected, 1e-15);
    s.world.integrator.next_stop = s.world.clock.time + 0.25 * s.world.clock.dt;
    const double stop = s.world.integrator.next_stop;
    s.program->step(s.world);
    EXPECT_TRUE(s.world.integrator.landed_on_stop);
    EXPECT_EQ(s.world.clock.time, stop);
    EXPECT_NEAR(s.world.cell.shift, std::fmod(s.world.clock.time * s.world.cell.ly, s.world.cell.lx), 1e-12);
}

// The first adaptive step of a Small run with the default spring bound, and the step the
// displacement rule alone would take.
std::pair<double, double> first_step_and_displacement_rule(model::ContactIntegrator springs, io::Scene* scene = nullptr)
{
    Small s(model::FlowType::shear, std::nullopt, model::Integrator::predictor_corrector, std::nullopt, springs);
    s.program->evaluate(s.world);
    const double max_u = s.world.particles.velocity_na.colwise().norm().maxCoeff();
    s.world.integrator.next_stop = 1.0;
    s.program->step(s.world);
    if (scene) *scene = s.scene;
    return {s.world.clock.dt, std::min(1e-3 / std::max(max_u, s.world.pairs.max_slip_speed), 1e-3)};
}

// With explicit springs the default spring bound (physics.md 8.5) caps the same step at
// 1 / (kt abar M_t) of an isolated contact of two spheres of radius 1, from the scene's law (kn auto
// at rate 0.05, kt = kn / 2); implicit springs with the stick-slip iteration at 20 / (kt abar M_t).
TEST(Integrate, AdaptiveStepIsCappedByTheSpringBound)
{
    EXPECT_EQ(model::auto_spring_dt_bound(model::ContactIntegrator::implicit_springs, 0), 4.0);
    EXPECT_EQ(model::auto_spring_dt_bound(model::ContactIntegrator::implicit_springs, 8), 20.0);
    io::Scene scene;
    const auto [dt, by_displacement] = first_step_and_displacement_rule(model::ContactIntegrator::explicit_springs, &scene);
    model::ContactLaw law;
    law.kn = io::resolved_kn(scene);
    law.kt = io::resolved_kt(scene);
    const auto rate = systems::spring_rate(1, 1, law, io::make_lubrication_law(scene.physics, law.kn), 1.0);
    EXPECT_NEAR(rate.mobility_t, 0.696, 1e-3);
    const double bound = model::auto_spring_dt_bound(model::ContactIntegrator::explicit_springs, 0);
    ASSERT_LT(bound / rate.rate, by_displacement) << "the bound must bind here to be tested";
    EXPECT_NEAR(dt, bound / rate.rate, 1e-15);

    const auto [dt_implicit, by_displacement_implicit] = first_step_and_displacement_rule(model::ContactIntegrator::implicit_springs);
    EXPECT_NEAR(dt_implicit, std::min(by_displacement_implicit, 20.0 / rate.rate), 1e-15);
}

// The order of each integrator, measured: three lubricated spheres (gaps 0.2 and 0.28, inside
// the lubrication range and out of contact for the whole window, so the right-hand side is smooth)
// after the same strain with steps h, h/2 and h/4, direct solves (no solver tolerance enters);
// the successive differences of the positions fall by 2^p.  (In the 50-sphere suspension of
// Small the same measurement gives about 1 for the predictor-corrector with lubrication on and 2
// with it off, which points at pairs crossing the lubrication cutoff, where the resistance jumps.)
Eigen::Matrix3Xd positions_after(model::FlowType flow, model::Integrator integrator, int steps, double strain)
{
    io::Scene scene = test_support::reference_scene(flow, 0.05);
    scene.numerics.integrator = integrator;
    scene.numerics.fixed_dt = strain / steps;
    scene.numerics.solver = model::Solver::direct;
    io::Configuration c = test_support::two_spheres({15, 15, 15}, 1.0, Eigen::Vector3d(15, 15, 15) + 2.2 * Eigen::Vector3d(0.8, 0.6, 0.0), 1.0);
    c.position.conservativeResize(3, 3);
    c.radius.conservativeResize(3);
    c.position.col(2) = Eigen::Vector3d(15, 15, 15) + 2.56 * Eigen::Vector3d(-0.6, 0.8, 0.0);
    c.radius(2) = 1.2;   // abar 1.1: gap 2.56 / 1.1 - 2 = 0.327
    auto sim = test_support::make_simulation(scene, c);
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;
    for (int k = 0; k < steps; ++k) {
        sim->program->step(w);
        for (std::size_t p = 0; p < w.pairs.size(); ++p) EXPECT_EQ(w.pairs.contact[p], 0);
    }
    EXPECT_NEAR(w.clock.time, strain, 1e-15);
    EXPECT_EQ(w.linear.solves, static_cast<std::uint64_t>(steps) * (integrator == model::Integrator::euler ? 1u : 2u))
        << "one solve per Euler step, two per predictor-corrector step";
    return w.particles.position;
}

double measured_order(model::FlowType flow, model::Integrator integrator)
{
    const double strain = 0.04;
    const Eigen::Matrix3Xd x1 = positions_after(flow, integrator, 8, strain),
                           x2 = positions_after(flow, integrator, 16, strain),
                           x4 = positions_after(flow, integrator, 32, strain);
    const double e1 = (x1 - x2).cwiseAbs().maxCoeff(), e2 = (x2 - x4).cwiseAbs().maxCoeff();
    std::cout << "differences " << e1 << " " << e2 << ", order " << std::log2(e1 / e2) << '\n';
    EXPECT_GT(e2, 1e-11) << "the differences must stand above round-off";
    return std::log2(e1 / e2);
}

TEST(Integrate, EulerIsFirstOrderInDt)
{
    for (const auto flow : {model::FlowType::shear, model::FlowType::extension})
        EXPECT_NEAR(measured_order(flow, model::Integrator::euler), 1.0, 0.2);
}

TEST(Integrate, PredictorCorrectorIsSecondOrderInDt)
{
    for (const auto flow : {model::FlowType::shear, model::FlowType::extension})
        EXPECT_NEAR(measured_order(flow, model::Integrator::predictor_corrector), 2.0, 0.2);
}

}  // namespace
