// Time integration bookkeeping (physics.md 8): the step that reaches the Kraynik-Reinelt
// period lands on it exactly and remaps; clock, strain and cell stay consistent; the
// adaptive dt follows disp_max and the spring bound; output stops are reached exactly; Euler runs.
#include "engine/cell_geometry.hpp"
#include "engine/packing.hpp"
#include "engine/world_setup.hpp"
#include "systems/contacts.hpp"
#include "systems/lubrication.hpp"
#include "systems/schedule.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

struct Small {
    engine::Scene scene;
    engine::World world;
    std::unique_ptr<engine::StepProgram> program;

    explicit Small(engine::FlowType flow, std::optional<double> fixed_dt = std::nullopt,
                   engine::Integrator integrator = engine::Integrator::predictor_corrector,
                   std::optional<double> spring_dt_bound = 0.0,
                   engine::ContactIntegrator springs = engine::ContactIntegrator::implicit_springs)
    {
        scene.numerics.contact_integrator = springs;
        scene.flow = flow;
        scene.rate = 0.05;
        scene.numerics.fixed_dt = fixed_dt;
        scene.numerics.spring_dt_bound = spring_dt_bound;
        scene.numerics.dt_max = 0;   // the displacement rule alone
        scene.numerics.integrator = integrator;
        engine::GeneratorSpec g;
        g.n = 50;
        g.phi = 0.3;
        g.aspect = {1, 1, 1};
        g.seed = 5;
        engine::setup_world(world, scene, engine::generate_packing(g, 2.9));
        program = systems::make_program(scene, world);
        program->initialise(world);
        world.integrator.next_stop = 1e300;
    }
};

TEST(Integrate, KraynikReineltStepLandsExactlyOnThePeriodAndRemaps)
{
    Small s(engine::FlowType::extension, 0.013);
    const double period = 2 * engine::kr_period_strain;   // in strain gamma = 2 eps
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
        const Eigen::Vector3d f = engine::fractional(s.world.cell, s.world.particles.position.col(k));
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(f[a], 0.0);
            EXPECT_LT(f[a], 1.0);
        }
    }
}

TEST(Integrate, AdaptiveStepFollowsDispMaxAndLandsOnTheNextStop)
{
    Small s(engine::FlowType::shear);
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

// With explicit springs the default spring bound (physics.md 8.5) caps the same step at
// 1 / (kt abar M_t) of an isolated contact of two spheres of radius 1, from the scene's law (kn auto
// at rate 0.05, kt = kn / 2); implicit springs take the displacement rule alone.
TEST(Integrate, AdaptiveStepIsCappedByTheSpringBound)
{
    EXPECT_EQ(engine::auto_spring_dt_bound(engine::ContactIntegrator::implicit_springs), 0.0);
    Small s(engine::FlowType::shear, std::nullopt, engine::Integrator::predictor_corrector, std::nullopt,
            engine::ContactIntegrator::explicit_springs);
    s.program->evaluate(s.world);
    const double max_u = s.world.particles.velocity_na.colwise().norm().maxCoeff();
    s.world.integrator.next_stop = 1.0;
    s.program->step(s.world);
    systems::ContactLaw law;
    law.kn = engine::resolved_kn(s.scene);
    law.kt = engine::resolved_kt(s.scene);
    const auto rate = systems::spring_rate(1, 1, law, systems::make_lubrication_law(s.scene.physics, law.kn), 1.0);
    EXPECT_NEAR(rate.mobility_t, 0.696, 1e-3);
    const double by_displacement = std::min(1e-3 / std::max(max_u, s.world.pairs.max_slip_speed), 1e-3);
    const double bound = engine::auto_spring_dt_bound(engine::ContactIntegrator::explicit_springs);
    ASSERT_LT(bound / rate.rate, by_displacement) << "the bound must bind here to be tested";
    EXPECT_NEAR(s.world.clock.dt, bound / rate.rate, 1e-15);
}

TEST(Integrate, EulerAndPredictorCorrectorAgreeToFirstOrderInDt)
{
    Small pc(engine::FlowType::shear, 1e-4), eu(engine::FlowType::shear, 1e-4, engine::Integrator::euler);
    for (int k = 0; k < 10; ++k) {
        pc.program->step(pc.world);
        eu.program->step(eu.world);
    }
    const double diff = (pc.world.particles.position - eu.world.particles.position).cwiseAbs().maxCoeff();
    EXPECT_GT(diff, 0.0);
    EXPECT_LT(diff, 1e-4);   // O(dt) per unit time over 1e-3 strain
    // Two solves per predictor-corrector step, one per Euler step (direct or iterative; an
    // iterative solve that hands over to a factorisation, as the automatic switch does, counts
    // among both and once among the fallbacks).
    const auto solves = [](const components::Linear& l) { return l.solves + l.pcg_solves - l.pcg_fallbacks; };
    EXPECT_EQ(solves(pc.world.linear), 2u * 10u);
    EXPECT_EQ(solves(eu.world.linear), 10u);
}

}  // namespace
