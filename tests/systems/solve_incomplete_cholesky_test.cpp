// solve_incomplete_cholesky_test.cpp: the block incomplete-Cholesky preconditioner and the solve
// path it serves.  Checked against dense linear algebra: on a pair graph without cycles the
// factor is the exact Cholesky factor; on any graph U^T U equals R on the kept blocks (what
// defines IC(0)) and differs only where fill was dropped; the preconditioner is symmetric; a
// breakdown of a positive definite matrix is rescued by scaling the diagonal; a matrix that is
// not positive definite is refused.  The solve path then equals the direct solve,
// is bitwise the same on 1 and 2 threads, and takes fewer iterations than block-Jacobi.
#include "systems/shared/block_incomplete_cholesky.hpp"
#include "systems/solve.hpp"
#include "engine/model/error.hpp"
#include "tests/support/reference_world.hpp"
#include "tests/support/solver_comparison.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>
#include <vector>

namespace {

using model::FlowType;

// A symmetric positive definite matrix of n particles' d x d blocks, non-zero on the diagonal
// blocks and on the listed pairs' blocks only (diagonally dominant by construction).
Eigen::MatrixXd block_matrix(int n, int d, const std::vector<std::pair<int, int>>& pairs, unsigned seed)
{
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n * d, n * d);
    for (const auto& [i, j] : pairs) {
        Eigen::MatrixXd b(d, d);
        for (int r = 0; r < d; ++r)
            for (int c = 0; c < d; ++c) b(r, c) = u(gen);
        a.block(i * d, j * d, d, d) = b;
        a.block(j * d, i * d, d, d) = b.transpose();
    }
    for (int k = 0; k < n; ++k) {
        Eigen::MatrixXd g(d, d);
        for (int r = 0; r < d; ++r)
            for (int c = 0; c < d; ++c) g(r, c) = u(gen);
        a.block(k * d, k * d, d, d) = g * g.transpose() + 2.0 * d * Eigen::MatrixXd::Identity(d, d);
    }
    a += 0.5 * static_cast<double>(pairs.size()) / n * d * Eigen::MatrixXd::Identity(n * d, n * d);   // dominance
    return a;
}

// The matrix in the solver's storage (components/linear.hpp): block column j holds its upper
// neighbours i < j in ascending order, then its diagonal rows.  `zero_pairs` are in the pattern
// with zero blocks (pairs in the list but out of range).
components::Linear stored(const Eigen::MatrixXd& a, int n, int d, const std::vector<std::pair<int, int>>& pairs,
                          const std::vector<std::pair<int, int>>& zero_pairs = {})
{
    std::vector<std::set<int>> upper(static_cast<std::size_t>(n));
    for (const auto& list : {pairs, zero_pairs})
        for (const auto& [i, j] : list) upper[static_cast<std::size_t>(std::max(i, j))].insert(std::min(i, j));
    components::Linear lin;
    lin.dofs_per_particle = d;
    lin.upper_count.assign(static_cast<std::size_t>(n), 0);
    lin.col_ptr.assign(1, 0);
    for (int j = 0; j < n; ++j) {
        lin.upper_count[static_cast<std::size_t>(j)] = static_cast<int>(upper[static_cast<std::size_t>(j)].size());
        for (int b = 0; b < d; ++b) {
            for (const int i : upper[static_cast<std::size_t>(j)])
                for (int r = 0; r < d; ++r) {
                    lin.row_index.push_back(i * d + r);
                    lin.values.push_back(a(i * d + r, j * d + b));
                }
            for (int r = 0; r <= b; ++r) {
                lin.row_index.push_back(j * d + r);
                lin.values.push_back(a(j * d + r, j * d + b));
            }
            lin.col_ptr.push_back(static_cast<int>(lin.row_index.size()));
        }
    }
    return lin;
}

// The preconditioner as a dense matrix: M^-1 applied to the identity's columns.
Eigen::MatrixXd dense_inverse(const systems::BlockIncompleteCholesky& ic, Eigen::Index dofs)
{
    Eigen::MatrixXd z;
    ic.apply(Eigen::MatrixXd::Identity(dofs, dofs), z);
    return z;
}

TEST(BlockIncompleteCholesky, OnATreeOfPairsItIsTheExactFactor)
{
    // A tree numbered from its leaves to its root: each particle has one neighbour after it, so
    // eliminating it creates no fill and IC(0) drops nothing.
    const std::vector<std::pair<int, int>> tree{{0, 3}, {1, 3}, {2, 4}, {3, 5}, {4, 5}, {5, 6}};
    for (const int d : {6, 3}) {
        SCOPED_TRACE(std::to_string(d) + " dofs per particle");
        const Eigen::MatrixXd a = block_matrix(7, d, tree, 1);
        systems::BlockIncompleteCholesky ic;
        const auto lin = stored(a, 7, d, tree, {{0, 6}, {2, 5}});   // zero blocks in the pattern change nothing
        ic.compute(lin, lin.values);
        EXPECT_EQ(ic.blocks(), tree.size());
        EXPECT_EQ(ic.shift(), 0);
        const Eigen::MatrixXd exact = a.inverse();
        EXPECT_LE((dense_inverse(ic, a.rows()) - exact).norm() / exact.norm(), 1e-12);
    }
}

TEST(BlockIncompleteCholesky, MatchesTheMatrixOnItsPatternAndDropsOnlyTheFill)
{
    // Rings and chords: cycles, so the exact factor would fill in.
    const int n = 12;
    std::vector<std::pair<int, int>> pairs;
    for (int k = 0; k < n; ++k) pairs.push_back({k, (k + 1) % n});
    for (const auto& chord : std::vector<std::pair<int, int>>{{0, 5}, {2, 9}, {3, 7}}) pairs.push_back(chord);
    const int d = 6;
    const Eigen::MatrixXd a = block_matrix(n, d, pairs, 2);
    systems::BlockIncompleteCholesky ic;
    const auto lin = stored(a, n, d, pairs);
    ic.compute(lin, lin.values);
    const Eigen::MatrixXd m = dense_inverse(ic, a.rows()).inverse();   // U^T U
    std::set<std::pair<int, int>> kept;
    for (const auto& [i, j] : pairs) kept.insert({std::min(i, j), std::max(i, j)});
    double on_pattern = 0, off_pattern = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
            const double diff = (m.block(i * d, j * d, d, d) - a.block(i * d, j * d, d, d)).norm();
            if (i == j || kept.count({i, j}))
                on_pattern = std::max(on_pattern, diff);
            else
                off_pattern = std::max(off_pattern, diff);
        }
    EXPECT_LE(on_pattern, 1e-10 * a.norm());
    EXPECT_GT(off_pattern, 1e-6 * a.norm()) << "with cycles some fill is dropped";
    // Symmetric: the preconditioner of a conjugate-gradient solve must be.
    const Eigen::MatrixXd inverse = dense_inverse(ic, a.rows());
    EXPECT_LE((inverse - inverse.transpose()).norm(), 1e-12 * inverse.norm());
}

// A positive definite matrix (smallest eigenvalue 0.035) on a ring of five with a chord whose
// IC(0) breaks down (found by a random search): the dropped fill leaves the last pivot
// negative.  Scaling the diagonal by 1 + 1e-3 or 1 + 1e-2 does not save it, 1 + 0.1 does.  Each
// entry is a multiple of the identity block, so the block factor behaves as the scalar one.
TEST(BlockIncompleteCholesky, ABreakdownIsRescuedByTheSmallestDiagonalScalingThatWorks)
{
    const double s[5][5] = {{1.859, -0.674, -0.682, 0.0, -0.669}, {-0.674, 1.891, 0.469, 0.0, 0.0},
                            {-0.682, 0.469, 1.58, -0.992, 0.0},   {0.0, 0.0, -0.992, 0.843, 0.321},
                            {-0.669, 0.0, 0.0, 0.321, 1.204}};
    const std::vector<std::pair<int, int>> pairs{{0, 1}, {0, 2}, {0, 4}, {1, 2}, {2, 3}, {3, 4}};
    for (const int d : {6, 3}) {
        SCOPED_TRACE(std::to_string(d) + " dofs per particle");
        Eigen::MatrixXd a(5 * d, 5 * d);
        for (int i = 0; i < 5; ++i)
            for (int j = 0; j < 5; ++j) a.block(i * d, j * d, d, d) = s[i][j] * Eigen::MatrixXd::Identity(d, d);
        ASSERT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues().minCoeff(), 0.03);
        systems::BlockIncompleteCholesky ic;
        const auto lin = stored(a, 5, d, pairs);
        ic.compute(lin, lin.values);
        EXPECT_EQ(ic.shift(), 0.1);
        const Eigen::MatrixXd inverse = dense_inverse(ic, a.rows());
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (inverse + inverse.transpose())).eigenvalues().minCoeff(), 0)
            << "the rescued factor still preconditions (positive definite)";
    }
}

TEST(BlockIncompleteCholesky, RefusesAMatrixThatIsNotPositiveDefinite)
{
    const std::vector<std::pair<int, int>> pairs{{0, 1}, {1, 2}};
    Eigen::MatrixXd a = block_matrix(3, 6, pairs, 3);
    a.block(6, 6, 6, 6) *= -1;   // a negative definite diagonal block: no shift of 1 + 1 rescues it
    systems::BlockIncompleteCholesky ic;
    const auto lin = stored(a, 3, 6, pairs);
    EXPECT_THROW(ic.compute(lin, lin.values), model::NumericalFailure);
}

io::Scene incomplete_scene(FlowType flow, double tolerance = 1e-10)
{
    return test_support::solver_scene(flow, model::Solver::incomplete_cholesky, tolerance);
}

using test_support::contacts_configuration;

TEST(SolveIncompleteCholesky, EqualsTheDirectSolveInFewerIterationsThanBlockJacobi)
{
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(test_support::flow_name(flow));
        auto sim = test_support::make_simulation(incomplete_scene(flow), contacts_configuration());
        sim->world.integrator.next_stop = 1e300;
        for (int k = 0; k < 5; ++k) sim->program->step(sim->world);
        sim->program->evaluate(sim->world);
        const auto& w = sim->world;
        EXPECT_EQ(w.linear.factorisations, 0u);
        EXPECT_EQ(w.linear.pcg_fallbacks, 0u);
        EXPECT_LE(w.linear.last_residual, 1e-10);
        EXPECT_LE((w.particles.velocity_na - test_support::direct_velocities(w)).norm() / w.particles.velocity_na.norm(), 1e-8);
        // The same matrix and right-hand sides from a zero start, preconditioned both ways.
        auto iterations = [&](model::Solver solver) {
            components::World copy = w;
            copy.linear.warm_split.resize(0, 0);
            systems::SolveOptions options;
            options.rotations = copy.linear.dofs_per_particle == 6;
            options.solver = solver;
            options.tolerance = 1e-10;
            systems::Solve solve(options);
            solve(copy);
            return copy.linear.last_iterations;
        };
        const int incomplete = iterations(model::Solver::incomplete_cholesky), jacobi = iterations(model::Solver::block_jacobi);
        EXPECT_LT(2 * incomplete, jacobi) << incomplete << " against block-Jacobi's " << jacobi;
        RecordProperty(std::string("iterations_") + test_support::flow_name(flow),
                       std::to_string(incomplete) + " " + std::to_string(jacobi));
    }
}

TEST(SolveIncompleteCholesky, FrictionalTrajectoryFollowsTheDirectPath)
{
    RecordProperty("position_stress_difference",
                   test_support::check_follows_direct([](FlowType flow) { return incomplete_scene(flow); }, contacts_configuration(),
                                                      [](const components::World& w) { EXPECT_EQ(w.linear.factorisations, 0u); }));
}

TEST(SolveIncompleteCholesky, BitwiseTheSameOnOneAndTwoThreads)
{
    // 40 steps: past one refresh of the factor.
    test_support::expect_bitwise_on_one_and_two_threads(incomplete_scene(FlowType::shear, 1e-6), 40);
}

// The factor serves preconditioner_refresh solves, then is computed from the matrix of the solve
// that finds it due; what it was computed from is kept (checkpoints carry it).
TEST(SolveIncompleteCholesky, TheFactorIsComputedAgainAfterItsRefreshCount)
{
    auto scene = incomplete_scene(FlowType::shear, 1e-8);
    scene.numerics.contact_integrator = model::ContactIntegrator::implicit_springs;   // each stage its own matrix
    auto sim = test_support::make_simulation(scene, contacts_configuration());
    sim->world.integrator.next_stop = 1e300;
    sim->program->step(sim->world);
    components::World w = sim->world;
    w.linear.preconditioner_values.clear();   // none yet
    systems::SolveOptions options;
    options.rotations = w.linear.dofs_per_particle == 6;
    options.solver = model::Solver::incomplete_cholesky;
    options.implicit_springs = true;
    options.preconditioner_refresh = 3;
    systems::Solve solve(options);
    solve.solve(w, false, 0);
    const std::vector<double> first = w.linear.preconditioner_values;
    EXPECT_EQ(first, w.linear.values);
    EXPECT_EQ(w.linear.preconditioner_age, 1);
    for (int k = 0; k < 2; ++k) solve.solve(w, false, 1);   // the corrector's matrix: c = dt / 2
    EXPECT_EQ(w.linear.preconditioner_age, 3);
    EXPECT_EQ(w.linear.preconditioner_values, first);
    solve.solve(w, false, 1);
    EXPECT_EQ(w.linear.preconditioner_age, 1);
    EXPECT_EQ(w.linear.preconditioner_values, w.linear.values);
    EXPECT_NE(w.linear.preconditioner_values, first);
}

}  // namespace
