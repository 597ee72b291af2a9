// brownian_test.cpp: the thermal forces (physics.md 16).
// - the random numbers are a pure function of their address, with the moments of N(0, 1);
// - a pair block's factor reproduces the block (sum over unit vectors z of y y^T = A), for a
//   lubricated pair near contact and a contact's dashpot;
// - the force of a lubricated cluster has covariance 2 kT R / dt for the assembled R;
// - free spheres (drag only, at rest) diffuse with D0 = kT / (6 pi eta0 a) and
//   Dr = kT / (8 pi eta0 a^3): <|dx|^2> = 6 D0 t and <|dtheta|^2> = 6 Dr t within 2 %;
// - two spheres with full lubrication and a repulsive potential sample the Boltzmann
//   distribution of their separation, r^2 exp(-U(r) / kT), with the predictor-corrector; the same
//   run with Euler (the same thermal force, no drift kT div R^-1) does not;
// - one and two threads step a Brownian suspension to the same bits;
// - at Pe = 1e6 a sheared suspension follows the non-Brownian run of the same forces.
#include "engine/model/random_stream.hpp"
#include "engine/model/units.hpp"
#include "engine/packing/packing.hpp"
#include "systems/brownian_force.hpp"
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <vector>

namespace {

using Vec3 = Eigen::Vector3d;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

// A Brownian scene with drag only, at rest (Pe = 0: kT = 1 in the solve's units, time in
// 6 pi eta0 a^3 / kT): D0 = 1, Dr = 3/4.
io::Scene free_scene(double dt)
{
    io::Scene s = test_support::reference_scene(model::FlowType::shear, 0.0);
    s.physics.brownian = true;
    s.physics.brownian_seed = 7;
    s.physics.lubrication = model::LubricationModel::none;
    s.physics.repulsion = false;
    s.physics.contacts = false;
    s.numerics.fixed_dt = dt;
    s.numerics.solver = model::Solver::direct;
    s.numerics.elide = false;   // rotations solved: their diffusion is measured
    return s;
}

// Steps without an output time to land on.
void at_rest(components::World& w)
{
    w.integrator.next_stop = 1e300;
    ASSERT_EQ(w.flow.grad_u, Eigen::Matrix3d::Zero()) << "rate 0 is rest";
}

// n spheres at volume fraction phi in a cube.
io::Configuration cubic_packing(int n, double phi, std::uint64_t seed)
{
    io::GeneratorSpec gen;
    gen.n = n;
    gen.phi = phi;
    gen.seed = seed;
    gen.aspect = {1, 1, 1};
    return packing::generate_packing(gen, 2.5);
}

Mat12 pair_matrix(const components::World& w, std::size_t p)
{
    Mat12 a;
    const auto& in = w.interactions;
    a << in.block_ii[p], in.block_ij[p], in.block_ij[p].transpose(), in.block_jj[p];
    return a;
}

}  // namespace

TEST(Brownian, RandomNumbersAreAPureFunctionOfTheirAddress)
{
    const model::RandomNumbers a(11), b(11), c(12);
    EXPECT_EQ(a.normals(5, model::RandomStream::pair, 3, 9, 1), b.normals(5, model::RandomStream::pair, 3, 9, 1));
    EXPECT_NE(a.normals(5, model::RandomStream::pair, 3, 9, 1), a.normals(6, model::RandomStream::pair, 3, 9, 1));
    EXPECT_NE(a.normals(5, model::RandomStream::pair, 3, 9, 1), a.normals(5, model::RandomStream::particle, 3, 9, 1));
    EXPECT_NE(a.normals(5, model::RandomStream::pair, 3, 9, 1), c.normals(5, model::RandomStream::pair, 3, 9, 1));
    // 40 000 numbers: mean 0 and variance 1 within 4 standard errors, no correlation of neighbours.
    double sum = 0, sum2 = 0, lag = 0, previous = 0;
    const int n = 40000;
    for (int k = 0; k < n / 4; ++k)
        for (const double z : a.normals(static_cast<std::uint64_t>(k), model::RandomStream::particle, 17, 0, 0)) {
            sum += z;
            sum2 += z * z;
            lag += z * previous;
            previous = z;
        }
    EXPECT_LT(std::abs(sum / n), 4 / std::sqrt(n));
    EXPECT_LT(std::abs(sum2 / n - 1), 4 * std::sqrt(2.0 / n));
    EXPECT_LT(std::abs(lag / n), 4 / std::sqrt(n));
}

// Sum over z = e_k of y(z) y(z)^T is L D L^T: the block itself, for blocks that are singular
// (a pair's rigid motions) and badly scaled (the squeeze term 1 / (h + delta) near contact).
TEST(Brownian, APairBlocksFactorReproducesTheBlock)
{
    for (const double h : {0.3, 1e-3, -1e-4}) {
        SCOPED_TRACE("gap " + std::to_string(h));
        io::Scene s = test_support::reference_scene(model::FlowType::shear, 1.0);
        const double half = 1.0 + 0.5 * h;
        const Vec3 n(0.6, 0.8, 0), c(15, 15, 15);
        auto sim = test_support::make_simulation(s, test_support::two_spheres(c - half * n, 1.0, c + half * n, 1.0));
        const Mat12 a = pair_matrix(sim->world, 0);
        ASSERT_GT(a.norm(), 0);
        Mat12 sum = Mat12::Zero();
        for (int k = 0; k < 12; ++k) {
            const Vec12 y = systems::correlated_force(a, Vec12::Unit(k));
            sum += y * y.transpose();
        }
        EXPECT_LT((sum - a).norm(), 1e-12 * a.norm());
    }
}

// A cluster of four lubricated spheres: the covariance of 20 000 draws against 2 kT R / dt.
TEST(Brownian, TheForceHasCovarianceTwoKTROverDt)
{
    io::Scene s = free_scene(1e-3);
    s.physics.lubrication = model::LubricationModel::tangential;
    s.rate = 2.0;   // kT = 1 / 2
    io::Configuration config = test_support::two_spheres(Vec3(14, 15, 15), 1.0, Vec3(16.05, 15, 15), 1.0);
    config.position.conservativeResize(3, 4);
    config.radius.conservativeResize(4);
    config.position.col(2) = Vec3(15.0, 16.8, 15.1);
    config.position.col(3) = Vec3(15.1, 15.9, 16.9);
    config.radius(2) = 1.0;
    config.radius(3) = 1.4;
    auto sim = test_support::make_simulation(s, config);
    auto& w = sim->world;
    systems::SolveOptions so;
    so.implicit_springs = false;
    systems::Solve solve(so);
    w.integrator.dt_pending = 1e-3;
    solve.assemble(w);
    const Eigen::MatrixXd r = systems::dense_matrix(w.linear);
    const systems::BrownianForce draw{};
    const int samples = 20000;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(24, 24);
    for (int k = 0; k < samples; ++k) {
        w.clock.step = k;
        draw(w);
        const Eigen::Map<const Eigen::VectorXd> f(w.brownian.force.data(), 24);
        cov += f * f.transpose();
    }
    cov *= w.integrator.dt_pending / (2.0 * 0.5 * samples);
    // Each entry within 4 standard errors, sqrt((R_ab^2 + R_aa R_bb) / samples).
    double worst = 0;
    for (int a = 0; a < 24; ++a)
        for (int b = 0; b < 24; ++b) {
            const double se = std::sqrt((r(a, b) * r(a, b) + r(a, a) * r(b, b)) / samples);
            worst = std::max(worst, std::abs(cov(a, b) - r(a, b)) / se);
        }
    std::printf("largest deviation of the covariance from 2 kT R / dt: %.2f standard errors\n", worst);
    EXPECT_LT(worst, 4.5);
    EXPECT_GT(r.norm(), 0);
}

// 500 free spheres at rest, twenty windows of 0.05 (50 steps of 1e-3): 10 000 samples of each
// displacement, whose mean square has a standard error of 0.8 %.
TEST(Brownian, FreeSpheresDiffuseWithTheStokesEinsteinCoefficients)
{
    const io::Configuration config = cubic_packing(500, 0.01, 3);
    auto sim = test_support::make_simulation(free_scene(1e-3), config);
    auto& w = sim->world;
    at_rest(w);
    const double d0 = 1.0, dr = 0.75, t = 0.05;
    const int n = 500;
    double msd = 0, msr = 0;
    const int windows = 20;
    for (int window = 0; window < windows; ++window) {
        Eigen::Matrix3Xd dx = Eigen::Matrix3Xd::Zero(3, n), dtheta = dx;
        for (int k = 0; k < 50; ++k) {
            const Eigen::Matrix3Xd before = w.particles.position;
            sim->program->step(w);
            for (int p = 0; p < n; ++p) {
                Vec3 step = w.particles.position.col(p) - before.col(p);
                for (int a = 0; a < 3; ++a) step(a) -= w.cell.basis(a, a) * std::round(step(a) / w.cell.basis(a, a));
                dx.col(p) += step;
            }
            dtheta += w.clock.dt * w.particles.omega_na;   // the corrector's, = the predictor's for free spheres
        }
        msd += dx.colwise().squaredNorm().sum();
        msr += dtheta.colwise().squaredNorm().sum();
    }
    msd /= static_cast<double>(n * windows);
    msr /= static_cast<double>(n * windows);
    std::printf("<|dx|^2> = %.4f (6 D0 t = %.4f), <|dtheta|^2> = %.4f (6 Dr t = %.4f)\n", msd, 6 * d0 * t, msr,
                6 * dr * t);
    EXPECT_NEAR(msd / (6 * d0 * t), 1.0, 0.02);
    EXPECT_NEAR(msr / (6 * dr * t), 1.0, 0.02);
}

namespace {

// Two spheres in a 6^3 cell at rest with full lubrication, the repulsion at F_R(0) = 40 kT / a with
// lambda = 0.1 (U(0) = 2 kT) and frictionless contacts (kn = 1000 kT / a^2) whose dashpot continues
// the lubrication at h -> 0 (t_c = 0: zeta_c = 1 / delta, ell_c = ln(1 / delta)), so that the
// mobility has no jump at contact.  Histogram of the separation over r in [2, 2.45), where the
// mobility is smooth: inside a contact it is constant and of order delta, too slow to sample here,
// and at h_max = 0.5 the lubrication stops with a jump.  The near-contact share r < 2.1 is also
// kept per block of the run, for its standard error.
struct Histogram {
    std::vector<double> edges{2.0, 2.03, 2.06, 2.1, 2.15, 2.2, 2.3, 2.45};
    std::vector<double> counts = std::vector<double>(7, 0.0);
    double total = 0;
    std::vector<double> near_by_block;
};

constexpr double near_contact = 2.1;

Histogram pair_histogram(model::Integrator integrator, long steps, int blocks)
{
    io::Scene s = free_scene(1e-3);
    s.physics.lubrication = model::LubricationModel::tangential;
    s.physics.repulsion = true;
    s.physics.repulsion_length = 0.1;
    s.physics.repulsion_strength = 40;
    s.physics.contacts = true;
    s.physics.mu_static = s.physics.mu_dynamic = 0;
    s.physics.kn = 1000;
    s.physics.contact_relaxation_time = 0;
    s.numerics.integrator = integrator;
    // The window ends inside h_max, where the sharp cutoff's mobility is smooth too; the measured
    // figures of physics.md 16 are this cutoff's (the continuous one: brownian_equilibrium_test).
    s.physics.lub_cutoff = model::LubricationCutoff::sharp;
    io::Configuration config = test_support::two_spheres(Vec3(1.5, 3, 3), 1.0, Vec3(4.0, 3, 3), 1.0);
    config.lx = config.ly = config.lz = 6;
    auto sim = test_support::make_simulation(s, config);
    auto& w = sim->world;
    at_rest(w);
    Histogram h;
    double block_total = 0, block_near = 0;
    for (long k = 0; k < steps; ++k) {
        sim->program->step(w);
        Vec3 d = w.particles.position.col(1) - w.particles.position.col(0);
        for (int a = 0; a < 3; ++a) d(a) -= 6.0 * std::round(d(a) / 6.0);   // the minimum image
        const double r = d.norm();
        if (r >= h.edges.front() && r < h.edges.back()) {
            h.total += 1;
            block_total += 1;
            block_near += r < near_contact ? 1 : 0;
            for (std::size_t b = 0; b + 1 < h.edges.size(); ++b)
                if (r >= h.edges[b] && r < h.edges[b + 1]) h.counts[b] += 1;
        }
        if ((k + 1) % (steps / blocks) == 0) {
            h.near_by_block.push_back(block_total > 0 ? block_near / block_total : 0.0);
            block_total = block_near = 0;
        }
    }
    return h;
}

// The Boltzmann fractions of the bins: r^2 exp(-U / kT) over each, over its integral on the window.
std::vector<double> boltzmann_fractions(const std::vector<double>& edges)
{
    model::RepulsionLaw law;
    law.length = 0.1;
    law.scale = 40;   // F_R(0) in kT / a: U in kT
    const auto weight = [&](double r) { return r * r * std::exp(-law.potential(1, 1, r - 2)); };
    const auto integral = [&](double lo, double hi) {
        const int m = 4000;
        double sum = 0;
        for (int k = 0; k < m; ++k) sum += weight(lo + (k + 0.5) * (hi - lo) / m);
        return sum * (hi - lo) / m;
    };
    const double all = integral(edges.front(), edges.back());
    std::vector<double> f;
    for (std::size_t b = 0; b + 1 < edges.size(); ++b) f.push_back(integral(edges[b], edges[b + 1]) / all);
    return f;
}

// Mean and standard error of the blocks' values.
std::pair<double, double> mean_and_error(const std::vector<double>& x)
{
    double m = 0, v = 0;
    for (const double a : x) m += a;
    m /= static_cast<double>(x.size());
    for (const double a : x) v += (a - m) * (a - m);
    return {m, std::sqrt(v / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()))};
}

}  // namespace

// 100 000 steps of 1e-3 each (the pair's relative diffusivity is 2 kT / (6 pi eta0 a) far from
// contact): the predictor-corrector's near-contact share is Boltzmann's within its errors and
// every bin within 20 %; Euler, with the same thermal force and no drift, piles the pair up at
// contact, where the lubrication slows it (measured 1.5-2.5 times Boltzmann's share).
TEST(Brownian, TwoSpheresSampleTheBoltzmannDistributionOnlyWithTheDrift)
{
    const long steps = 100000;
    const int blocks = 20;
    const Histogram pc = pair_histogram(model::Integrator::predictor_corrector, steps, blocks);
    const Histogram euler = pair_histogram(model::Integrator::euler, steps, blocks);
    const std::vector<double> expected = boltzmann_fractions(pc.edges);
    double worst_pc = 0, expected_near = 0;
    for (std::size_t b = 0; b < expected.size(); ++b) {
        const double fp = pc.counts[b] / pc.total, fe = euler.counts[b] / euler.total;
        std::printf("r in [%.2f, %.2f): Boltzmann %.4f  predictor-corrector %.4f  Euler %.4f\n", pc.edges[b],
                    pc.edges[b + 1], expected[b], fp, fe);
        worst_pc = std::max(worst_pc, std::abs(fp / expected[b] - 1));
        if (pc.edges[b + 1] <= near_contact) expected_near += expected[b];
    }
    const auto [near_pc, error_pc] = mean_and_error(pc.near_by_block);
    const auto [near_euler, error_euler] = mean_and_error(euler.near_by_block);
    std::printf("share of r < %.1f: Boltzmann %.4f, predictor-corrector %.4f +- %.4f, Euler %.4f +- %.4f; "
                "largest bin deviation (predictor-corrector) %.3f\n",
                near_contact, expected_near, near_pc, error_pc, near_euler, error_euler, worst_pc);
    EXPECT_LT(std::abs(near_pc - expected_near), 3 * error_pc);
    EXPECT_LT(worst_pc, 0.2);
    EXPECT_GT(near_euler - expected_near, 5 * error_euler);
    EXPECT_GT(near_euler, 1.4 * expected_near);
}

TEST(Brownian, OneAndTwoThreadsGiveTheSameBits)
{
    const io::Configuration config = cubic_packing(100, 0.4, 5);
    io::Scene s = free_scene(2e-4);
    s.physics.lubrication = model::LubricationModel::tangential;
    s.physics.repulsion = true;
    s.physics.contacts = true;
    s.physics.kn = 1e3;
    s.physics.kt = 5e2;
    s.rate = 10;   // Pe
    std::vector<Eigen::Matrix3Xd> ends;
    for (const int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        auto sim = test_support::make_simulation(s, config);
        sim->world.integrator.next_stop = 1e300;
        for (int k = 0; k < 50; ++k) sim->program->step(sim->world);
        ends.push_back(sim->world.particles.position);
    }
    EXPECT_TRUE(ends[0] == ends[1]);
    EXPECT_GT((ends[0] - config.position).norm(), 0);
}

// At Pe = 1e6 (kT = 1e-6 F_H a) with F_R(0) = 1e6 kT / a, the repulsion of a non-Brownian run at
// rate 1, a sheared suspension follows the non-Brownian trajectory to within the thermal
// displacement, sqrt(2 kT t) ~ 2e-4 a over the 200 steps, and its kappa to within 1 %.
TEST(Brownian, AtLargePecletASuspensionFollowsTheNonBrownianRun)
{
    const io::Configuration config = cubic_packing(100, 0.45, 2);
    io::Scene s = test_support::reference_scene(model::FlowType::shear, 1.0);
    s.numerics.fixed_dt = 1e-4;
    s.physics.mu_static = s.physics.mu_dynamic = 0.5;
    s.physics.lub_cutoff = model::LubricationCutoff::continuous;   // the Brownian default, for both
    io::Scene b = s;
    b.rate = 1e6;
    b.physics.brownian = true;
    b.physics.repulsion_strength = 1e6;
    std::vector<Eigen::Matrix3Xd> ends;
    std::vector<double> kappas;
    for (const io::Scene* scene : {&s, &b}) {
        auto sim = test_support::make_simulation(*scene, config);
        auto& w = sim->world;
        w.integrator.next_stop = 1e300;
        for (int k = 0; k < 200; ++k) {
            sim->program->request_stress(k == 199);
            sim->program->step(w);
        }
        ends.push_back(w.particles.position);
        kappas.push_back(model::response_functions(model::stress_in_eta0_epsdot(w.stress.total()), w.flow).kappa);
    }
    const double apart = (ends[0] - ends[1]).cwiseAbs().maxCoeff();
    std::printf("largest position difference %.2e; kappa %.5g (non-Brownian) %.5g (Pe 1e6)\n", apart, kappas[0], kappas[1]);
    EXPECT_GT(apart, 0);
    EXPECT_LT(apart, 2e-3);
    EXPECT_NEAR(kappas[1] / kappas[0], 1.0, 0.01);
}
