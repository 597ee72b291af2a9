// solve_block_jacobi_test.cpp: the block-Jacobi solve path: conjugate gradients
// preconditioned by the particles' diagonal blocks, with no factorisation.  Its block
// mat-vec equals the stored triangle's symmetric product, its answer equals the direct solve of
// the same matrix to the tolerance asked for, a frictional trajectory follows the direct one,
// the result is bitwise the same on 1 and 2 threads, and a solve that fails falls back to a
// factorisation.
#include "systems/shared/block_jacobi.hpp"
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"
#include "tests/support/solver_comparison.hpp"
#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using model::FlowType;
using test_support::flow_name;
using test_support::direct_velocities;
using test_support::sci;

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

io::Scene jacobi_scene(FlowType flow, double tolerance = 1e-10)
{
    return test_support::solver_scene(flow, model::Solver::block_jacobi, tolerance);
}

using test_support::contacts_configuration;

// A world a few steps into a frictional run, its matrix assembled (contacts, lubrication, springs).
std::unique_ptr<test_support::Simulation> stepped(FlowType flow, double tolerance = 1e-10, int steps = 5)
{
    auto sim = test_support::make_simulation(jacobi_scene(flow, tolerance), contacts_configuration());
    sim->world.integrator.next_stop = 1e300;
    for (int k = 0; k < steps; ++k) sim->program->step(sim->world);
    sim->program->evaluate(sim->world);
    return sim;
}

// Squeeze-only lubrication without friction: no torque, so 3 unknowns per particle (elided).
io::Scene translational_scene(FlowType flow)
{
    auto scene = jacobi_scene(flow);
    scene.physics.lubrication = model::LubricationModel::normal;
    scene.physics.mu_static = 0;
    scene.physics.mu_dynamic = 0;
    return scene;
}

TEST(SolveBlockJacobi, BlockMatVecEqualsTheSymmetricProductOfTheStoredTriangle)
{
    for (const int dofs : {6, 3}) {
        SCOPED_TRACE(std::to_string(dofs) + " dofs per particle");
        const auto scene = dofs == 6 ? jacobi_scene(FlowType::shear) : translational_scene(FlowType::shear);
        auto sim = test_support::make_simulation(scene, contacts_configuration());
        sim->world.integrator.next_stop = 1e300;
        for (int k = 0; k < 3; ++k) sim->program->step(sim->world);
        const auto& lin = sim->world.linear;
        ASSERT_EQ(lin.dofs_per_particle, dofs);
        systems::SymmetricBlocks rows;
        rows.build(lin);
        rows.fill(lin);
        Eigen::MatrixXd x = Eigen::MatrixXd::Random(lin.rhs.rows(), 3), y;
        rows.multiply(x, y);
        for (int c = 0; c < 3; ++c) {
            const Eigen::VectorXd expected = systems::symmetric_multiply(lin, x.col(c));
            EXPECT_LE((y.col(c) - expected).norm() / expected.norm(), 1e-14) << "column " << c;
        }
    }
}

TEST(SolveBlockJacobi, TranslationalTrajectoryFollowsTheDirectPath)
{
    RecordProperty("position_stress_difference",
                   test_support::check_follows_direct(translational_scene, contacts_configuration(), [](const components::World& w) {
                       EXPECT_EQ(w.linear.dofs_per_particle, 3);
                       EXPECT_EQ(w.linear.factorisations, 0u);
                   }));
}

TEST(SolveBlockJacobi, DiagonalBlockInverseUndoesEachBlock)
{
    auto sim = stepped(FlowType::extension);
    const auto& lin = sim->world.linear;
    systems::DiagonalBlockInverse inverse;
    inverse.compute(lin);
    const Eigen::MatrixXd dense = systems::dense_matrix(lin);
    const int d = lin.dofs_per_particle;
    Eigen::MatrixXd r = Eigen::MatrixXd::Random(lin.rhs.rows(), 1), z;
    inverse.apply(r, z);
    double worst = 0;
    for (Eigen::Index k = 0; k < dense.rows() / d; ++k) {
        const Eigen::VectorXd back = dense.block(k * d, k * d, d, d) * z.middleRows(k * d, d);
        worst = std::max(worst, (back - r.middleRows(k * d, d)).norm() / r.middleRows(k * d, d).norm());
    }
    EXPECT_LE(worst, 1e-12);
}

TEST(SolveBlockJacobi, EqualsTheDirectSolveWithoutAnyFactorisation)
{
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto sim = stepped(flow);
        const auto& w = sim->world;
        const auto& lin = w.linear;
        EXPECT_EQ(lin.factorisations, 0u);
        EXPECT_EQ(lin.analyses, 0u);
        EXPECT_EQ(lin.pcg_fallbacks, 0u);
        EXPECT_EQ(lin.pcg_solves, 11u);   // 5 steps of two stages, and the split solve
        EXPECT_LE(lin.last_residual, 1e-10);
        for (int c = 0; c < 3; ++c) {
            const Eigen::VectorXd b = lin.rhs.col(c);
            const double res = (systems::symmetric_multiply(lin, lin.solution.col(c)) - b).norm() / b.norm();
            EXPECT_LE(res, 1e-10) << "rhs column " << c;
        }
        const double err = relative(w.particles.velocity_na, direct_velocities(w));
        EXPECT_LE(err, 1e-8);
        RecordProperty(std::string("iterations_error_") + flow_name(flow), std::to_string(lin.last_iterations) + " " + sci(err));
    }
}

TEST(SolveBlockJacobi, TighterToleranceTakesMoreIterationsAndGivesSmallerErrors)
{
    RecordProperty("tolerance_iterations_error",
                   test_support::check_tolerance_sweep([](double tol) { return stepped(FlowType::shear, tol, 3); }));
}

TEST(SolveBlockJacobi, FrictionalTrajectoryFollowsTheDirectPath)
{
    RecordProperty("position_stress_difference",
                   test_support::check_follows_direct([](FlowType flow) { return jacobi_scene(flow); }, contacts_configuration(),
                                                      [](const components::World& w) { EXPECT_EQ(w.linear.factorisations, 0u); }));
}

TEST(SolveBlockJacobi, BitwiseTheSameOnOneAndTwoThreads)
{
    test_support::expect_bitwise_on_one_and_two_threads(jacobi_scene(FlowType::shear), 20);
}

// The predictor's and the corrector's velocities differ by more than either changes from one
// step to the next when contacts are stiff, so each stage starts from its own last solution.
TEST(SolveBlockJacobi, EachStageStartsItsIterationsFromItsOwnLastSolution)
{
    auto sim = stepped(FlowType::shear, 1e-8);
    components::World w = sim->world;
    systems::SolveOptions options;
    options.rotations = w.linear.dofs_per_particle == 6;
    options.solver = model::Solver::block_jacobi;
    options.tolerance = 1e-8;
    systems::Solve solve(options);
    solve.solve(w, false, 0);
    const Eigen::VectorXd converged = w.linear.warm_total;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(converged.size());

    w.linear.warm_stage[1] = converged;   // the corrector's own last solution: already converged
    w.linear.warm_stage[0] = zero;
    w.linear.warm_total = zero;
    solve.solve(w, false, 1);
    EXPECT_EQ(w.linear.last_iterations, 0);

    solve.solve(w, false, 0);              // the predictor's own: zero, though the last total is converged
    EXPECT_GT(w.linear.last_iterations, 10);
    EXPECT_TRUE(w.linear.warm_stage[1] == converged) << "a predictor solve leaves the corrector's warm start";
    EXPECT_LE((w.linear.warm_stage[0] - converged).norm(), 1e-6 * converged.norm());
}

TEST(SolveBlockJacobi, ASolveThatDoesNotConvergeFallsBackToAFactorisation)
{
    auto sim = stepped(FlowType::shear);
    components::World w = sim->world;
    w.linear.warm_split.resize(0, 0);   // a cold start: two iterations cannot reach the tolerance
    w.linear.warm_total.resize(0);
    for (auto& warm : w.linear.warm_stage) warm.resize(0);
    systems::SolveOptions options;
    options.rotations = w.linear.dofs_per_particle == 6;
    options.solver = model::Solver::block_jacobi;
    options.block_jacobi_max_iterations = 2;
    systems::Solve solve(options);
    const auto before = w.linear;
    solve(w);
    EXPECT_EQ(w.linear.pcg_fallbacks - before.pcg_fallbacks, 1u);
    EXPECT_EQ(w.linear.analyses - before.analyses, 1u);
    EXPECT_EQ(w.linear.factorisations - before.factorisations, 1u);
    EXPECT_LE(w.linear.last_residual, 1e-12);
    EXPECT_LE(relative(w.particles.velocity_na, direct_velocities(sim->world)), 1e-12);
}

}  // namespace

namespace {

// The automatic path: incomplete Cholesky until a solve needs more than `switch_iterations`,
// then the factor (pcg) until the next neighbour rebuild.  At rate 0.05 on this configuration a
// solve from a zero start takes about 90 iterations (block-Jacobi: about 190).
io::Scene automatic_scene(FlowType flow, int switch_iterations)
{
    auto scene = jacobi_scene(flow);
    scene.numerics.solver = model::Solver::automatic;
    scene.numerics.switch_iterations = switch_iterations;
    return scene;
}

TEST(SolveAutomatic, StaysWithIncompleteCholeskyWhileItConvergesWithinTheSwitch)
{
    auto sim = test_support::make_simulation(automatic_scene(FlowType::shear, 5000), contacts_configuration());
    sim->world.integrator.next_stop = 1e300;
    for (int k = 0; k < 5; ++k) sim->program->step(sim->world);
    const auto& lin = sim->world.linear;
    EXPECT_EQ(lin.factorisations, 0u);
    EXPECT_EQ(lin.analyses, 0u);
    EXPECT_FALSE(lin.preconditioner_values.empty()) << "preconditioned by an incomplete factor";
    EXPECT_GT(lin.pcg_iterations, 10u * lin.pcg_solves);   // iterations, not the factor path's few
}

// The cost model (solve.cpp): flops at mat-vec speed, the factorisation 2x faster, the
// triangular solves 1.25x slower, 20 flops of vector work per dof, a factorisation every 10
// solves and 7 iterations per solve of the factor path.
TEST(SolveAutomatic, SwitchLimitIsTheBreakEvenOfTheCostModel)
{
    // The bench's N = 500 pattern (bench/solver_bench): 2230 live blocks, 343 Mflop, 847k entries.
    // By hand: block-Jacobi iteration 2*36*(2*2230 + 500) + 2*36*500 + 20*3000 = 453120 flops;
    // factor iteration 357120 + 1.25*4*847000 + 60000 = 4652120; factor-path solve
    // 343e6 / 2 / 10 + 7 * 4652120 = 49714840; 49714840 / 453120 = 109.7.
    EXPECT_EQ(systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3), 110);
    // A free factor leaves only its 7 iterations, each dearer than a block-Jacobi one.
    const int free_factor = systems::Solve::switch_limit(500, 6, 2230, 0, 0);
    EXPECT_GE(free_factor, 1);
    EXPECT_LE(free_factor, 7);
    // Dearer factors (larger N: more fill per particle) move the switch up, to the cap.
    EXPECT_LT(systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3), systems::Solve::switch_limit(500, 6, 2230, 686e6, 847e3));
    EXPECT_EQ(systems::Solve::switch_limit(500, 6, 2230, 1e15, 847e3), 5000);
    // Three dofs per particle (rotation elided): the same arithmetic with d = 3.
    const double jac = 2 * 9 * (2 * 2230 + 500) + 2 * 9 * 500 + 20 * 1500.0;
    const double fac = 2 * 9 * (2 * 2230 + 500) + 1.25 * 4 * 2e5 + 20 * 1500.0;
    EXPECT_EQ(systems::Solve::switch_limit(500, 3, 2230, 4e7, 2e5), static_cast<int>(std::ceil((4e7 / 20 + 7 * fac) / jac)));
}

// Implicit springs: the factor path refactorises every 3 solves and takes 8 iterations per solve.
TEST(SolveAutomatic, SwitchLimitWithImplicitSpringsCountsTheirStalerFactor)
{
    // By hand, the bench's pattern: 343e6 / 2 / 3 + 8 * 4652120 = 94383627; / 453120 = 208.3.
    EXPECT_EQ(systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3, true), 209);
    EXPECT_GT(systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3, true), systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3));
    EXPECT_EQ(systems::Solve::switch_limit(500, 6, 2230, 1e15, 847e3, true), 5000);
}

// Iterations preconditioned by the incomplete factor cost two triangular sweeps more (as many
// blocks as the mat-vec, with the diagonal blocks), so fewer of them break even.
TEST(SolveAutomatic, SwitchLimitOfIncompleteCholeskyIterations)
{
    // By hand: iteration 357120 + 2*36*(2*2230 + 2*500) + 60000 = 810240 flops; 49714840 / 810240 = 61.4.
    EXPECT_EQ(systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3, false, true), 62);
    // With implicit springs: 94383627 / 810240 = 116.5.
    EXPECT_EQ(systems::Solve::switch_limit(500, 6, 2230, 343e6, 847e3, true, true), 117);
}

// By cost (the default): on this N = 500 configuration at rate 0.05 an incomplete-Cholesky solve
// takes about 90 iterations, beyond the model's break-even (about 60), so it switches and then
// follows the direct path like pcg.
TEST(SolveAutomatic, ByCostSwitchesWhereTheFactorIsCheaperAndFollowsTheDirectPath)
{
    RecordProperty("position_stress_difference",
                   test_support::check_follows_direct([](FlowType flow) { return automatic_scene(flow, 0); },
                                                      contacts_configuration(), [](const components::World& w) {
                                                          const auto& lin = w.linear;
                                                          EXPECT_GT(lin.switch_limit, 50);
                                                          EXPECT_LT(lin.switch_limit, 190);
                                                          EXPECT_GE(lin.analyses, 1u);   // the model's inputs
                                                          EXPECT_GE(lin.factorisations, 1u);
                                                          EXPECT_GE(lin.pcg_fallbacks, 1u);   // the switches
                                                      }));
}

TEST(SolveAutomatic, SwitchesToTheFactorWhenBlockJacobiNeedsMoreAndFollowsTheDirectPath)
{
    RecordProperty("position_stress_difference",
                   test_support::check_follows_direct([](FlowType flow) { return automatic_scene(flow, 50); },
                                                      contacts_configuration(), [](const components::World& w) {
                                                          const auto& lin = w.linear;
                                                          EXPECT_GE(lin.factorisations, 1u);
                                                          EXPECT_GE(lin.pcg_fallbacks, 1u);   // the switches
                                                          EXPECT_LE(lin.pcg_fallbacks, lin.analyses);   // one per pattern at most
                                                          EXPECT_LE(lin.last_iterations, 20);   // pcg after the switch
                                                      }));
}

}  // namespace
