// run_faults_test.cpp: failures are loud and safe.  Each fault is injected after a step of a
// real run (or arises from the scene): a NaN position, a NaN contact force, a negative radius
// that makes the factorisation fail, a non-finite force given to any solver, and an overlap
// beyond numerics.max_overlap from contacts far too soft.  The run must stop with a
// NumericalFailure naming the step, strain, particle(s) and quantity, and leave a checkpoint
// of the last good state that loads, is finite, and lies before the failure.
#include "engine/io/checkpoint.hpp"
#include "engine/model/error.hpp"
#include "systems/solve.hpp"
#include "tests/support/run_folder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using model::FlowType;
namespace fs = std::filesystem;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// Runs `scene` with `inject` applied after step `at`; returns the failure message.
std::string failure_of(const io::Scene& scene, long at, const std::function<void(components::World&)>& inject,
                       double* failed_at)
{
    auto r = test_support::setup_run(scene);
    simulation::RunOptions options;
    options.after_step = [&](components::World& w) {
        if (w.clock.step == at) inject(w);
    };
    std::ostringstream log;
    try {
        simulation::run(scene, r->world, *r->program, log, options);
    } catch (const model::NumericalFailure& e) {
        *failed_at = r->world.clock.time;
        return e.what();
    }
    return "";
}

// The checkpoint left behind loads, holds finite positions and lies before the failure.
void expect_last_good_checkpoint(const io::Scene& scene, double failed_at)
{
    auto fresh = test_support::setup_run(scene);
    io::LoopState loop;
    ASSERT_NO_THROW(io::load_checkpoint(scene.output.dir, io::checkpoint_scene_key(scene), fresh->world, loop));
    EXPECT_TRUE(fresh->world.particles.position.allFinite());
    EXPECT_TRUE(fresh->world.particles.radius.minCoeff() > 0);
    EXPECT_LT(fresh->world.clock.time, failed_at);
    fs::remove_all(scene.output.dir);
}

void expect_contains(const std::string& text, std::initializer_list<const char*> parts)
{
    for (const char* p : parts) EXPECT_NE(text.find(p), std::string::npos) << "'" << p << "' missing in: " << text;
}

TEST(RunFaults, NanPositionStopsTheRunNamingTheParticle)
{
    const auto scene = test_support::small_run_scene(FlowType::shear, 0.05, 0.1, "fault_position");
    double at = 0;
    const auto e = failure_of(scene, 30, [](components::World& w) { w.particles.position(1, 7) = nan; }, &at);
    expect_contains(e, {"step 30", "strain", "non-finite position of particle 7", "checkpoint.bin"});
    expect_last_good_checkpoint(scene, at);
}

TEST(RunFaults, NanContactForceStopsTheRunNamingThePair)
{
    const auto scene = test_support::small_run_scene(FlowType::extension, 0.05, 0.1, "fault_force");
    double at = 0;
    const auto e = failure_of(scene, 25, [](components::World& w) { w.interactions.load_contact(2, 3) = nan; }, &at);
    expect_contains(e, {"step 25", "non-finite contact force of pair 3 (particles"});
    expect_last_good_checkpoint(scene, at);
}

TEST(RunFaults, FailedFactorisationStopsTheRunNamingTheParticle)
{
    auto scene = test_support::small_run_scene(FlowType::shear, 0.05, 0.1, "fault_factor");
    scene.numerics.solver = model::Solver::direct;
    double at = 0;
    const auto e = failure_of(scene, 20, [](components::World& w) { w.particles.radius[12] = -1.0; }, &at);
    expect_contains(e, {"not positive definite", "particle 12", "step 21", "strain"});   // the step after the injection
    expect_last_good_checkpoint(scene, at);
}

TEST(RunFaults, NonFiniteForceIsRefusedByEverySolverBeforeAnyParticleMoves)
{
    for (const auto solver : {model::Solver::direct, model::Solver::pcg, model::Solver::block_jacobi,
                              model::Solver::automatic}) {
        SCOPED_TRACE(static_cast<int>(solver));
        auto scene = test_support::small_run_scene(FlowType::shear, 0.05, 0.1, "fault_solution");
        auto r = test_support::setup_run(scene);
        r->program->initialise(r->world);
        auto& w = r->world;
        systems::SolveOptions options;
        options.solver = solver;
        systems::Solve solve(options);
        solve(w);   // a clean solve first: pcg and auto then iterate on the kept factor or blocks
        ASSERT_EQ(w.linear.dofs_per_particle, 6);
        const Eigen::Matrix3Xd before = w.particles.velocity_na;
        w.interactions.load_strain(4, 0) = std::numeric_limits<double>::infinity();   // a torque of pair 0's i
        try {
            solve(w);
            ADD_FAILURE() << "a non-finite right-hand side gave a velocity";
        } catch (const model::NumericalFailure& e) {
            const std::string particle = "of particle " + std::to_string(w.pairs.i[0]);
            expect_contains(e.what(), {"non-finite torque", particle.c_str(), "step 0"});
        }
        EXPECT_EQ(w.particles.velocity_na, before);
        fs::remove_all(scene.output.dir);
    }
}

TEST(RunFaults, OverlapBeyondTheLimitStopsTheRunNamingBothParticles)
{
    auto scene = test_support::small_run_scene(FlowType::shear, 0.1, 0.5, "fault_overlap");
    scene.physics.kn = 20.0;   // far too soft at this rate: overlaps grow past 0.1 a
    scene.physics.kt = 10.0;
    double at = 0;
    const auto e = failure_of(scene, -1, [](components::World&) {}, &at);
    expect_contains(e, {"overlap", "of the smaller radius in pair", "(particles", "exceeds numerics.max_overlap = 0.1"});
    expect_last_good_checkpoint(scene, at);
}

}  // namespace
