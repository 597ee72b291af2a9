// solve_test.cpp: the resistance system R dV = b (physics.md 4.1, 4.8, 7, 13.6).
// The CHOLMOD solution has a relative residual below 1e-10 on a dense configuration with
// contacts; it equals a dense Eigen LLT solve of a matrix assembled independently from the
// per-pair blocks; R is symmetric positive definite with smallest eigenvalue at least the
// Stokes drag; the symbolic analysis runs once per neighbour rebuild and the numerical
// factorisation once per solve; the 3-dof path (squeeze-only lubrication, no friction) gives
// the velocities and stresses of the full 6-dof path with zero rotations.
#include "engine/packing/packing.hpp"
#include "engine/model/resistance_functions.hpp"
#include "systems/solve.hpp"
#include "systems/stress.hpp"
#include "tests/support/reference_world.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

using test_support::sci;

using model::FlowType;

using test_support::flow_name;

int count(const std::vector<std::uint8_t>& flags)
{
    int n = 0;
    for (auto f : flags) n += f;
    return n;
}

// A random overlap-free packing in a cubic periodic box (engine/packing/packing.hpp).
io::Configuration random_packing(int n, double phi, double size_ratio, std::uint64_t seed, const io::Scene& scene)
{
    io::GeneratorSpec g;
    g.n = n;
    g.phi = phi;
    g.size_ratio = size_ratio;
    g.aspect = {1, 1, 1};
    g.seed = seed;
    return packing::generate_packing(g, simulation::scene_interaction_range(scene, size_ratio));
}

// R (6N x 6N) and b (6N x 3: strain, contact, repulsion) assembled densely and directly from
// the drag (4.1) and the per-pair blocks and loads (4.8, 7), independently of the slot map.
struct DenseSystem {
    Eigen::MatrixXd r, b;
};

DenseSystem dense_system(const components::World& w, double drag)
{
    const auto n = static_cast<Eigen::Index>(w.particles.size());
    const auto& pairs = w.pairs;
    const auto& inter = w.interactions;
    DenseSystem s{Eigen::MatrixXd::Zero(6 * n, 6 * n), Eigen::MatrixXd::Zero(6 * n, 3)};
    for (Eigen::Index k = 0; k < n; ++k) {
        const double a = w.particles.radius[k];
        for (int c = 0; c < 3; ++c) {
            s.r(6 * k + c, 6 * k + c) = drag * a;
            s.r(6 * k + 3 + c, 6 * k + 3 + c) = drag * 4.0 / 3.0 * a * a * a;
        }
    }
    const bool has_contact = static_cast<std::size_t>(inter.load_contact.cols()) == pairs.size();
    const bool has_repulsion = inter.repulsion.size() == pairs.size();
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const auto c = static_cast<Eigen::Index>(p);
        const Eigen::Index i = pairs.i[p], j = pairs.j[p];
        s.r.block<6, 6>(6 * i, 6 * i) += inter.block_ii[p];
        s.r.block<6, 6>(6 * i, 6 * j) += inter.block_ij[p];
        s.r.block<6, 6>(6 * j, 6 * i) += inter.block_ij[p].transpose();
        s.r.block<6, 6>(6 * j, 6 * j) += inter.block_jj[p];
        s.b.block<6, 1>(6 * i, 0) += inter.load_strain.col(c).segment<6>(0);
        s.b.block<6, 1>(6 * j, 0) += inter.load_strain.col(c).segment<6>(6);
        if (has_contact) {
            s.b.block<6, 1>(6 * i, 1) += inter.load_contact.col(c).segment<6>(0);
            s.b.block<6, 1>(6 * j, 1) += inter.load_contact.col(c).segment<6>(6);
        }
        if (has_repulsion) {
            s.b.block<3, 1>(6 * i, 2) -= inter.repulsion[p] * pairs.normal.col(c);
            s.b.block<3, 1>(6 * j, 2) += inter.repulsion[p] * pairs.normal.col(c);
        }
    }
    return s;
}

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

// No torque can arise: squeeze-only lubrication and frictionless contacts (3 dofs elide rotations).
io::Scene squeeze_only_frictionless_scene(FlowType flow)
{
    auto scene = test_support::reference_scene(flow, 0.05);
    scene.physics.lubrication = model::LubricationModel::normal;
    scene.physics.mu_static = 0;
    scene.physics.mu_dynamic = 0;
    scene.numerics.solver = model::Solver::direct;   // both paths factorise: they agree to round-off
    return scene;
}

}  // namespace

TEST(Solve, RelativeResidualIsBelow1e10ForEachRightHandSideOnTheDenseConfigurationWithContacts)
{
    const auto config = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    double worst = 0;
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto sim = test_support::make_simulation(test_support::reference_scene(flow, 0.05), config);
        sim->program->evaluate(sim->world);
        const auto& lin = sim->world.linear;
        ASSERT_EQ(lin.dofs_per_particle, 6);
        ASSERT_GT(count(sim->world.pairs.contact), 100);
        for (int c = 0; c < 3; ++c) {
            SCOPED_TRACE("rhs column " + std::to_string(c));
            const Eigen::VectorXd x = lin.solution.col(c), b = lin.rhs.col(c);
            ASSERT_GT(b.norm(), 0.0);
            const double res = (systems::symmetric_multiply(lin, x) - b).norm() / b.norm();
            EXPECT_LT(res, 1e-10);
            worst = std::max(worst, res);
        }
    }
    RecordProperty("max_relative_residual", sci(worst));
}

// The storage and the factorisation, not the coefficients: the dense side adds the same pair
// blocks directly.  The coefficients are proven against an independent dense system in
// cluster_known_answer_test.cpp and by the reference tests.
TEST(Solve, CholmodSolutionEqualsDenseLltSolveOfTheSamePairBlocksAddedDirectlyForFortySpheres)
{
    double worst = 0;
    for (const double ratio : {1.0, 1.4}) {
        for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
            SCOPED_TRACE(std::string(flow_name(flow)) + " size ratio " + std::to_string(ratio));
            auto scene = test_support::reference_scene(flow, 0.05);
            scene.numerics.solver = model::Solver::direct;   // the factorisation itself, not an iteration
            const auto config = random_packing(ratio == 1.0 ? 40 : 60, 0.5, ratio, 7, scene);
            auto sim = test_support::make_simulation(scene, config);
            sim->program->evaluate(sim->world);
            const auto& w = sim->world;
            const auto& lin = w.linear;
            ASSERT_EQ(lin.dofs_per_particle, 6);
            EXPECT_GT(count(w.pairs.tracked), static_cast<int>(w.particles.size()));

            // The slot-map assembly equals the direct one (drag + three blocks per pair).
            const DenseSystem dense = dense_system(w, 1.0);
            const Eigen::MatrixXd stored = systems::dense_matrix(lin);
            EXPECT_LE((stored - dense.r).cwiseAbs().maxCoeff(), 1e-13 * dense.r.cwiseAbs().maxCoeff());
            EXPECT_LE((lin.rhs - dense.b).cwiseAbs().maxCoeff(), 1e-13 * dense.b.cwiseAbs().maxCoeff());

            // Sparse supernodal Cholesky = dense LLT, per right-hand side.
            const Eigen::LLT<Eigen::MatrixXd> llt(dense.r);
            ASSERT_EQ(llt.info(), Eigen::Success);
            const Eigen::MatrixXd x = llt.solve(dense.b);
            for (int c = 0; c < 3; ++c) {
                if (dense.b.col(c).norm() == 0) continue;
                const double err = relative(lin.solution.col(c), x.col(c));
                EXPECT_LT(err, 1e-10) << "column " << c;
                worst = std::max(worst, err);
            }
        }
    }
    RecordProperty("max_relative_difference", sci(worst));
}

TEST(Solve, ResistanceMatrixIsSymmetricPositiveDefiniteWithSmallestEigenvalueAtLeastTheDrag)
{
    using namespace model::resistance;
    for (const double ratio : {1.0, 1.4}) {
        for (const double drag : {1.0, 0.5}) {
            for (const std::uint64_t seed : {1u, 2u}) {
                SCOPED_TRACE("size ratio " + std::to_string(ratio) + " drag " + std::to_string(drag) + " seed " +
                             std::to_string(seed));
                auto scene = test_support::reference_scene(FlowType::shear, 0.05);
                scene.physics.drag = drag;
                const auto config = random_packing(ratio == 1.0 ? 40 : 60, 0.5, ratio, seed, scene);
                auto sim = test_support::make_simulation(scene, config);
                sim->program->evaluate(sim->world);
                const auto& w = sim->world;

                // Every pair block: R^ji = (R^ij)^T (the block the formula gives for ji) and
                // symmetric diagonal blocks.
                int active = 0;
                for (std::size_t p = 0; p < w.pairs.size(); ++p) {
                    const double zeta = w.interactions.zeta[p], ell = w.interactions.ell[p];
                    if (zeta == 0 && ell == 0) continue;
                    ++active;
                    const auto coeffs = pair_coefficients(w.particles.radius[w.pairs.i[p]], w.particles.radius[w.pairs.j[p]]);
                    const Block6 rji = pair_block(coeffs, ji, w.pairs.normal.col(static_cast<Eigen::Index>(p)), zeta, ell);
                    const double scale = w.interactions.block_ii[p].cwiseAbs().maxCoeff();
                    EXPECT_LE((rji - w.interactions.block_ij[p].transpose()).cwiseAbs().maxCoeff(), 1e-14 * scale);
                    EXPECT_LE((w.interactions.block_ii[p] - w.interactions.block_ii[p].transpose()).cwiseAbs().maxCoeff(), 1e-14 * scale);
                    EXPECT_LE((w.interactions.block_jj[p] - w.interactions.block_jj[p].transpose()).cwiseAbs().maxCoeff(), 1e-14 * scale);
                }
                EXPECT_GT(active, static_cast<int>(w.particles.size()));

                // Smallest eigenvalue >= c_sd min_i min(a_i, 4/3 a_i^3) (13.6).
                const Eigen::MatrixXd r = systems::dense_matrix(w.linear);
                const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(r, Eigen::EigenvaluesOnly);
                double bound = 1e300;
                for (Eigen::Index k = 0; k < w.particles.radius.size(); ++k) {
                    const double a = w.particles.radius[k];
                    bound = std::min(bound, drag * std::min(a, 4.0 / 3.0 * a * a * a));
                }
                const double lmin = eig.eigenvalues().minCoeff(), lmax = eig.eigenvalues().maxCoeff();
                EXPECT_GE(lmin, bound - 1e-12 * lmax) << "lambda_min " << lmin << " lambda_max " << lmax;
                RecordProperty("lambda_min_max_bound_r" + std::to_string(ratio) + "_d" + std::to_string(drag) + "_s" +
                                   std::to_string(seed),
                               sci(lmin) + " " + sci(lmax) + " " + sci(bound));
            }
        }
    }
}

TEST(Solve, SymbolicAnalysisRunsOncePerNeighbourRebuildAndFactorisationOncePerSolve)
{
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        for (const auto integrator : {model::Integrator::predictor_corrector, model::Integrator::euler}) {
            const bool pc = integrator == model::Integrator::predictor_corrector;
            if (!pc && flow == FlowType::extension) continue;
            SCOPED_TRACE(std::string(flow_name(flow)) + (pc ? " predictor-corrector" : " euler"));
            // A thin Verlet skin makes the list rebuild every few tens of steps.
            auto scene = test_support::reference_scene(flow, 0.05);
            scene.numerics.integrator = integrator;
            scene.numerics.fixed_dt = 1e-3;
            scene.numerics.skin = 0.1;
            scene.numerics.solver = model::Solver::direct;   // the pcg path: solve_pcg_test.cpp
            const auto config = random_packing(40, 0.5, 1.0, 3, scene);
            auto sim = test_support::make_simulation(scene, config);
            auto& w = sim->world;
            w.integrator.next_stop = 1e300;
            const int steps = 1000;   // the issue asks for the count per 1000 steps
            int evaluations = 0;
            for (int k = 0; k < steps; ++k) {
                if (k % 40 == 0) {
                    sim->program->evaluate(w);
                    ++evaluations;
                }
                sim->program->step(w);
            }
            // A last evaluation solves after the final rebuild too.
            sim->program->evaluate(w);
            ++evaluations;
            EXPECT_GE(w.neighbours.rebuilds, 4u);
            EXPECT_EQ(w.linear.analyses, w.neighbours.rebuilds);
            EXPECT_EQ(w.linear.factorisations, static_cast<std::uint64_t>((pc ? 2 : 1) * steps + evaluations));
            EXPECT_EQ(w.linear.solves, w.linear.factorisations);
            RecordProperty(std::string("rebuilds_") + flow_name(flow) + (pc ? "_pc" : "_euler"),
                           std::to_string(w.neighbours.rebuilds));
        }
    }
}

TEST(Solve, SqueezeOnlyFrictionlessSceneSolvesThreeDofsAndMatchesTheSixDofPath)
{
    const auto reference = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto scene = squeeze_only_frictionless_scene(flow);

        // N = 500: the 3-dof solve against CHOLMOD with all six dofs on a copy of the world.
        auto sim = test_support::make_simulation(scene, reference);
        sim->program->evaluate(sim->world);
        const auto& w3 = sim->world;
        ASSERT_EQ(w3.linear.dofs_per_particle, 3);
        ASSERT_EQ(w3.linear.rhs.rows(), 3 * static_cast<Eigen::Index>(w3.particles.size()));
        ASSERT_GT(count(w3.pairs.contact), 100);
        EXPECT_EQ(w3.particles.omega_na.cwiseAbs().maxCoeff(), 0.0);

        components::World w6 = w3;
        systems::SolveOptions options;
        options.solver = model::Solver::direct;
        options.rotations = true;
        systems::Solve solve6(options);
        solve6(w6);
        systems::Stress stress6;
        stress6.volume = w6.cell.volume();
        stress6(w6);
        ASSERT_EQ(w6.linear.dofs_per_particle, 6);
        EXPECT_LE(relative(w3.particles.velocity_na, w6.particles.velocity_na), 1e-12);
        RecordProperty(std::string("velocity_stress_difference_") + flow_name(flow),
                       sci(relative(w3.particles.velocity_na, w6.particles.velocity_na)) + " " +
                           sci((w3.stress.total() - w6.stress.total()).cwiseAbs().maxCoeff() /
                               w6.stress.total().cwiseAbs().maxCoeff()));
        EXPECT_LE(w6.particles.omega_na.cwiseAbs().maxCoeff(), 1e-14 * w6.particles.velocity_na.cwiseAbs().maxCoeff());
        const double s = w6.stress.total().cwiseAbs().maxCoeff();
        EXPECT_LE((w3.stress.total() - w6.stress.total()).cwiseAbs().maxCoeff(), 1e-12 * s);
        EXPECT_LE((w3.stress.hydrodynamic - w6.stress.hydrodynamic).cwiseAbs().maxCoeff(), 1e-12 * s);
        EXPECT_LE((w3.stress.contact - w6.stress.contact).cwiseAbs().maxCoeff(), 1e-12 * s);
        EXPECT_LE((w3.stress.repulsive - w6.stress.repulsive).cwiseAbs().maxCoeff(), 1e-12 * s);

        // N = 40 with contacts: the 3-dof velocities against a dense 6N solve of the pair blocks.
        const auto small = random_packing(40, 0.5, 1.0, 5, scene);
        auto sim40 = test_support::make_simulation(scene, small);
        sim40->program->evaluate(sim40->world);
        const auto& w = sim40->world;
        ASSERT_EQ(w.linear.dofs_per_particle, 3);
        const DenseSystem dense = dense_system(w, 1.0);
        const Eigen::LLT<Eigen::MatrixXd> llt(dense.r);
        ASSERT_EQ(llt.info(), Eigen::Success);
        const Eigen::VectorXd x = llt.solve(dense.b).rowwise().sum();
        const auto n = static_cast<Eigen::Index>(w.particles.size());
        Eigen::Matrix3Xd u(3, n), omega(3, n);
        for (Eigen::Index k = 0; k < n; ++k) {
            u.col(k) = x.segment<3>(6 * k);
            omega.col(k) = x.segment<3>(6 * k + 3);
        }
        EXPECT_LE(relative(w.particles.velocity_na, u), 1e-12);
        RecordProperty(std::string("dense_6n_difference_") + flow_name(flow), sci(relative(w.particles.velocity_na, u)));
        EXPECT_LE(omega.cwiseAbs().maxCoeff(), 1e-14 * u.cwiseAbs().maxCoeff());
    }
}

TEST(Solve, ElidedRotationsGiveTheSixDofTrajectoryTo1e10)
{
    const auto reference = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        auto scene = squeeze_only_frictionless_scene(flow);
        scene.numerics.fixed_dt = 1e-4;
        auto full = scene;
        full.numerics.elide = false;
        auto a = test_support::make_simulation(scene, reference);
        auto b = test_support::make_simulation(full, reference);
        for (auto* s : {a.get(), b.get()}) {
            s->world.integrator.next_stop = 1e300;
            for (int k = 0; k < 12; ++k) s->program->step(s->world);
            s->program->evaluate(s->world);
        }
        ASSERT_EQ(a->world.linear.dofs_per_particle, 3);
        ASSERT_EQ(b->world.linear.dofs_per_particle, 6);
        const double dx = (a->world.particles.position - b->world.particles.position).cwiseAbs().maxCoeff();
        const double ds = (a->world.stress.total() - b->world.stress.total()).norm() / b->world.stress.total().norm();
        EXPECT_LE(dx, 1e-10);
        EXPECT_LE(ds, 1e-10);
        RecordProperty(std::string("position_stress_difference_") + flow_name(flow), sci(dx) + " " + sci(ds));
    }
}
