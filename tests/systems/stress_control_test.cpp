// stress_control_test.cpp: stress control (physics.md 8.7).  The rate the split predicts for a
// state, imposed on that state by a plain rate-controlled solve with freshly computed forces,
// gives the stress asked for; a stress-controlled run holds the target at every output row in
// each flow; one and two threads give the same bytes.
#include "engine/model/cell_geometry.hpp"
#include "engine/model/units.hpp"
#include "systems/rate_control.hpp"
#include "tests/support/run_folder.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <sstream>

namespace {

using model::FlowType;

io::Scene stress_scene(FlowType flow, double stress, double strain, const std::string& name, double beta3 = 0)
{
    io::Scene s = test_support::small_run_scene(flow, 0.05, strain, name);
    s.control = model::Control::stress;
    s.stress = stress;
    s.rate = model::stress_start_rate(stress);
    s.numerics.solver = model::Solver::direct;
    if (flow == FlowType::mixed) {
        const double ratio = model::mixed_aspect(beta3);
        s.beta3 = beta3;
        s.particles.generator->aspect = {std::sqrt(ratio), 1 / std::sqrt(ratio), 1};
    }
    return s;
}

// eps_dot kappa in F_R(0)/a^2 of the world's latest stress.
double dissipative_stress_now(const components::World& world)
{
    const auto r = model::response_functions(model::stress_in_eta0_epsdot(world.stress.total()), world.flow);
    return model::dissipative_stress(r.kappa, world.stress.rate);
}

TEST(StressControl, TheRateThatTheSplitPredictsGivesTheTargetWhenImposedOnTheState)
{
    // A stress-controlled run into contacts; its final state carries 0.08 at the rate it found.
    io::Scene scene = stress_scene(FlowType::shear, 0.08, 0.15, "stress_control_predicts");
    auto r = test_support::setup_run(scene);
    std::ostringstream log;
    simulation::run(scene, r->world, *r->program, log);
    auto& world = r->world;
    ASSERT_GT(world.stress.contacts, 0) << "the state should have contacts, whose dashpots resist the repulsion-driven motion";
    EXPECT_NEAR(dissipative_stress_now(world) / 0.08, 1.0, 1e-10);

    // Other targets from the same state: the predicted rate, imposed with a rate-controlled solve
    // at forces recomputed for it, gives each target.
    const components::Stress at_found = world.stress;
    const double found = world.control.rate;
    for (double target : {0.02, 0.08, 0.3}) {
        const double rate = systems::rate_for_stress(at_found, world.flow, found, target);
        ASSERT_GT(rate, 0);
        world.control.stress_target = 0;
        world.control.rate = rate;
        r->program->control_changed(world);
        r->program->evaluate(world);
        EXPECT_NEAR(world.stress.rate, rate, 0);
        EXPECT_NEAR(dissipative_stress_now(world) / target, 1.0, 1e-9) << "target " << target << ", rate " << rate;
    }
    std::filesystem::remove_all(scene.output.dir);
}

TEST(StressControl, EveryOutputRowHoldsTheTargetInEachFlow)
{
    struct Case {
        FlowType flow;
        double beta3;
        const char* name;
    };
    for (const Case c : {Case{FlowType::shear, 0, "stress_rows_shear"}, Case{FlowType::extension, 0, "stress_rows_extension"},
                         Case{FlowType::mixed, 0.5, "stress_rows_mixed"}}) {
        const double target = 0.05;
        io::Scene scene = stress_scene(c.flow, target, 0.1, c.name, c.beta3);
        auto r = test_support::setup_run(scene);
        std::ostringstream log;
        simulation::run(scene, r->world, *r->program, log);
        const auto rows = test_support::read_series(scene.output.dir + "/timeseries.tsv");
        ASSERT_EQ(rows.size(), 11u) << c.name;
        double lo = 1e300, hi = 0;
        for (std::size_t k = 0; k < rows.size(); ++k) {
            const double rate = rows[k].at("rate"), kappa = rows[k].at("kappa");
            EXPECT_NEAR(rows[k].at("stress") / target, 1.0, 1e-9) << c.name << " row " << k;
            EXPECT_NEAR(model::dissipative_stress(kappa, rate) / target, 1.0, 1e-8) << c.name << " row " << k;
            lo = std::min(lo, rate);
            hi = std::max(hi, rate);
        }
        EXPECT_GT(hi, lo * 1.01) << c.name << ": the rate should follow the state";
        std::filesystem::remove_all(scene.output.dir);
    }
}

// The rate of every solve comes from reductions over pairs: they must not depend on the threads.
TEST(StressControl, OneAndTwoThreadsGiveTheSameTimeSeries)
{
    std::string series[2];
    for (int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        io::Scene scene = stress_scene(FlowType::extension, 0.05, 0.05, "stress_threads" + std::to_string(threads));
        scene.numerics.solver = model::Solver::automatic;
        auto r = test_support::setup_run(scene);
        std::ostringstream log;
        simulation::run(scene, r->world, *r->program, log);
        series[threads - 1] = test_support::read_file(scene.output.dir + "/timeseries.tsv");
        std::filesystem::remove_all(scene.output.dir);
    }
    EXPECT_FALSE(series[0].empty());
    EXPECT_TRUE(series[0] == series[1]) << "1 and 2 threads differ";
}

}  // namespace
