// solve_pcg_test.cpp: the pcg solve path: conjugate gradients preconditioned
// by the factor of an earlier matrix and warm-started from the last solution.  Its answer
// equals the direct solve of the same matrix to the tolerance asked for, the tolerance knob
// trades iterations for error, the refactorisation threshold controls how often the matrix is
// factorised, and a frictional trajectory follows the direct one.
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"
#include "tests/support/solver_comparison.hpp"
#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using model::FlowType;
using test_support::flow_name;
using test_support::direct_velocities;
using test_support::sci;

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

io::Scene pcg_scene(FlowType flow, double tolerance = 1e-10, int refactor = 8)
{
    auto scene = test_support::solver_scene(flow, model::Solver::pcg, tolerance);
    scene.numerics.refactor_iterations = refactor;
    return scene;
}

using test_support::contacts_configuration;

TEST(SolvePcg, EqualsTheDirectSolveOfTheSameMatrixWhenPreconditionedByAnOlderFactor)
{
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto sim = test_support::make_simulation(pcg_scene(flow, 1e-10, 1000), contacts_configuration());
        auto& w = sim->world;
        w.integrator.next_stop = 1e300;
        sim->program->evaluate(w);   // first solve: factorises
        for (int k = 0; k < 5; ++k) sim->program->step(w);
        sim->program->evaluate(w);   // split solve at the new state, factor of an older matrix
        const auto& lin = w.linear;
        EXPECT_GT(lin.pcg_solves, 0u);
        EXPECT_LT(lin.factorisations, lin.pcg_solves + lin.solves);
        EXPECT_GT(lin.last_iterations, 0);
        EXPECT_LE(lin.last_residual, 1e-10);
        // The residual reported is the true one, column by column.
        for (int c = 0; c < 3; ++c) {
            const Eigen::VectorXd b = lin.rhs.col(c);
            const double res = (systems::symmetric_multiply(lin, lin.solution.col(c)) - b).norm() / b.norm();
            EXPECT_LE(res, 1e-10) << "rhs column " << c;
        }
        const double err = relative(w.particles.velocity_na, direct_velocities(w));
        EXPECT_LE(err, 1e-8);
        RecordProperty(std::string("iterations_error_") + flow_name(flow),
                       std::to_string(lin.last_iterations) + " " + sci(err));
    }
}

TEST(SolvePcg, TighterToleranceTakesMoreIterationsAndGivesSmallerErrors)
{
    RecordProperty("tolerance_iterations_error", test_support::check_tolerance_sweep([](double tol) {
        auto sim = test_support::make_simulation(pcg_scene(FlowType::shear, tol, 1000), contacts_configuration());
        auto& w = sim->world;
        w.integrator.next_stop = 1e300;
        sim->program->evaluate(w);
        for (int k = 0; k < 3; ++k) sim->program->step(w);
        sim->program->evaluate(w);
        return sim;
    }));
}

TEST(SolvePcg, RefactorisationThresholdSetsHowOftenTheMatrixIsFactorised)
{
    const int steps = 60;
    std::uint64_t previous = 0;
    std::string record;
    for (const int threshold : {1000, 8, 1}) {
        SCOPED_TRACE("refactor_iterations " + std::to_string(threshold));
        auto sim = test_support::make_simulation(pcg_scene(FlowType::extension, 1e-10, threshold), contacts_configuration());
        auto& w = sim->world;
        w.integrator.next_stop = 1e300;
        for (int k = 0; k < steps; ++k) sim->program->step(w);
        const auto& lin = w.linear;
        EXPECT_EQ(lin.solves + lin.pcg_solves - lin.pcg_fallbacks, 2u * steps);
        // A factorisation happens on the first solve, after each symbolic analysis, after each
        // solve past the threshold and on each fallback: never more, and more often for a lower
        // threshold.
        EXPECT_GE(lin.factorisations, lin.analyses);
        EXPECT_GT(lin.factorisations, previous);
        if (threshold == 1000) {
            EXPECT_EQ(lin.factorisations, lin.analyses + lin.pcg_fallbacks);
        }
        previous = lin.factorisations;
        record += std::to_string(threshold) + ":" + std::to_string(lin.factorisations) + "/" +
                  std::to_string(lin.pcg_iterations) + " ";
    }
    EXPECT_LT(previous, 2u * steps + 1);
    RecordProperty("threshold_factorisations_iterations", record);
}

TEST(SolvePcg, FrictionalTrajectoryFollowsTheDirectPath)
{
    RecordProperty("position_stress_difference",
                   test_support::check_follows_direct([](FlowType flow) { return pcg_scene(flow); }, contacts_configuration(),
                                                      [](const components::World& w) { EXPECT_GT(w.linear.pcg_solves, 70u); }));
}

}  // namespace
