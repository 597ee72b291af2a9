// brownian_equilibrium_test.cpp: N Brownian spheres at rest sample the equilibrium of their pair
// potential whatever the hydrodynamics (physics.md 16).  Label `long` (about 20 minutes on a core).
// 100 spheres at phi 0.3 in a cube, a near-hard repulsion (U(0) = 20 kT, lambda = 0.05 a) and
// frictionless contacts; g(r) over r in [2, 3) from
// - Metropolis Monte Carlo of the same potential (the reference: it knows no mobility);
// - the predictor-corrector with drag only (constant mobility, no drift to get right);
// - the predictor-corrector with full lubrication (the drift kT div M from its second solve);
// - Euler with full lubrication (the same thermal force, no drift), which must fail.
// Also printed: the cavity function y = g exp(U / kT) at the Barker-Henderson diameter against
// Carnahan-Starling's contact value at the effective volume fraction.
#include "engine/model/units.hpp"
#include "engine/packing/packing.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace {

constexpr double lambda = 0.05, strength = 800, kn = 1e4;   // F_R(0) in kT / a; Derjaguin: U(0) = 20 kT
constexpr double r_lo = 2.0, r_hi = 3.0, bin = 0.05;
constexpr int bins = 20;

// The pair potential of two unit spheres at centre distance r, in kT: the repulsion of the engine's
// law and, overlapping, the contact spring kn g^2 / 2.
double pair_potential(double r)
{
    model::RepulsionLaw law;
    law.length = lambda;
    law.scale = strength;
    const double g = r - 2.0;
    return law.potential(1, 1, g) + (g < 0 ? 0.5 * kn * g * g : 0.0);
}

struct Gr {
    std::vector<double> counts = std::vector<double>(bins, 0.0);
    std::vector<std::vector<double>> blocks;   // per block: g of each bin
    double frames = 0;
};

// Adds the pair distances of one configuration (minimum image in a cube of side l).
void count_pairs(const Eigen::Matrix3Xd& x, double l, std::vector<double>& counts)
{
    const auto n = x.cols();
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = i + 1; j < n; ++j) {
            Eigen::Vector3d d = x.col(j) - x.col(i);
            for (int a = 0; a < 3; ++a) d(a) -= l * std::round(d(a) / l);
            const double r = d.norm();
            if (r >= r_lo && r < r_hi) counts[static_cast<std::size_t>((r - r_lo) / bin)] += 1;
        }
}

// g of each bin from counts over `frames` configurations of n spheres in volume v.
std::vector<double> normalised(const std::vector<double>& counts, double frames, double n, double v)
{
    std::vector<double> g(bins);
    for (int b = 0; b < bins; ++b) {
        const double r0 = r_lo + b * bin, r1 = r0 + bin;
        const double ideal = frames * 0.5 * n * (n - 1) / v * 4.0 / 3.0 * model::pi * (r1 * r1 * r1 - r0 * r0 * r0);
        g[static_cast<std::size_t>(b)] = counts[static_cast<std::size_t>(b)] / ideal;
    }
    return g;
}

io::Configuration start(double& l)
{
    io::GeneratorSpec gen;
    gen.n = 100;
    gen.phi = 0.3;
    gen.seed = 4;
    gen.aspect = {1, 1, 1};
    io::Configuration c = packing::generate_packing(gen, 2.5);
    l = c.lx;
    return c;
}

// Metropolis over `sweeps` sweeps after as many for equilibration, sampled each sweep in 10 blocks.
Gr monte_carlo(int sweeps)
{
    double l = 0;
    const io::Configuration c = start(l);
    Eigen::Matrix3Xd x = c.position;
    const auto n = x.cols();
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double step = 0.15;
    auto energy_of = [&](Eigen::Index k, const Eigen::Vector3d& at) {
        double e = 0;
        for (Eigen::Index j = 0; j < n; ++j) {
            if (j == k) continue;
            Eigen::Vector3d d = x.col(j) - at;
            for (int a = 0; a < 3; ++a) d(a) -= l * std::round(d(a) / l);
            const double r = d.norm();
            if (r < 3.0) e += pair_potential(r);
        }
        return e;
    };
    Gr gr;
    std::vector<double> block(bins, 0.0);
    double block_frames = 0;
    for (int s = 0; s < 2 * sweeps; ++s) {
        for (Eigen::Index m = 0; m < n; ++m) {
            const auto k = static_cast<Eigen::Index>(u(rng) * static_cast<double>(n));
            const Eigen::Vector3d trial = x.col(k) + step * Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
            const double de = energy_of(k, trial) - energy_of(k, x.col(k));
            if (de <= 0 || u(rng) < std::exp(-de)) x.col(k) = trial;
        }
        if (s < sweeps) continue;
        count_pairs(x, l, block);
        block_frames += 1;
        if ((s - sweeps + 1) % (sweeps / 10) == 0) {
            gr.blocks.push_back(normalised(block, block_frames, static_cast<double>(n), l * l * l));
            for (int b = 0; b < bins; ++b) gr.counts[static_cast<std::size_t>(b)] += block[static_cast<std::size_t>(b)];
            gr.frames += block_frames;
            block.assign(bins, 0.0);
            block_frames = 0;
        }
    }
    return gr;
}

// Brownian dynamics at rest, dt = 1e-4 of 6 pi eta0 a^3 / kT, sampled every 20 steps after `skip` time.
Gr brownian(model::LubricationModel lubrication, model::Integrator integrator, double time, double skip)
{
    double l = 0;
    const io::Configuration c = start(l);
    io::Scene s = test_support::reference_scene(model::FlowType::shear, 0.0);
    s.physics.brownian = true;
    s.physics.brownian_seed = 3;
    s.physics.lubrication = lubrication;
    s.physics.repulsion = true;
    s.physics.repulsion_length = lambda;
    s.physics.repulsion_strength = strength;
    s.physics.contacts = true;
    s.physics.mu_static = s.physics.mu_dynamic = 0;
    s.physics.kn = kn;
    s.physics.contact_relaxation_time = 0;   // the dashpot continues the lubrication at contact
    s.numerics.integrator = integrator;
    s.numerics.fixed_dt = 1e-4;
    s.numerics.solver_tolerance = 1e-6;
    auto sim = test_support::make_simulation(s, c);
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;
    const long steps = std::lround(time / 1e-4), skipped = std::lround(skip / 1e-4), per_block = (steps - skipped) / 10;
    Gr gr;
    std::vector<double> block(bins, 0.0);
    double block_frames = 0;
    for (long k = 0; k < steps; ++k) {
        sim->program->step(w);
        if (k < skipped || (k + 1) % 20 != 0) continue;
        count_pairs(w.particles.position, l, block);
        block_frames += 1;
        if ((k + 1 - skipped) % per_block == 0) {
            gr.blocks.push_back(normalised(block, block_frames, 100.0, l * l * l));
            for (int b = 0; b < bins; ++b) gr.counts[static_cast<std::size_t>(b)] += block[static_cast<std::size_t>(b)];
            gr.frames += block_frames;
            block.assign(bins, 0.0);
            block_frames = 0;
        }
    }
    return gr;
}

// The mean over the blocks of g averaged over bins [b0, b1), and its standard error.
std::pair<double, double> shell(const Gr& gr, int b0, int b1)
{
    std::vector<double> v;
    for (const auto& g : gr.blocks) {
        double sum = 0;
        for (int b = b0; b < b1; ++b) sum += g[static_cast<std::size_t>(b)];
        v.push_back(sum / (b1 - b0));
    }
    double m = 0, var = 0;
    for (double a : v) m += a;
    m /= static_cast<double>(v.size());
    for (double a : v) var += (a - m) * (a - m);
    return {m, std::sqrt(var / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()))};
}

}  // namespace

TEST(BrownianEquilibrium, NSpheresSampleTheMonteCarloPairDistributionOnlyWithTheDrift)
{
    const Gr mc = monte_carlo(20000);
    const Gr drag = brownian(model::LubricationModel::none, model::Integrator::predictor_corrector, 22, 2);
    const Gr lub = brownian(model::LubricationModel::tangential, model::Integrator::predictor_corrector, 22, 2);
    const Gr euler = brownian(model::LubricationModel::tangential, model::Integrator::euler, 22, 2);

    double l = 0;
    start(l);
    const double v = l * l * l;
    const auto g_mc = normalised(mc.counts, mc.frames, 100, v), g_drag = normalised(drag.counts, drag.frames, 100, v),
               g_lub = normalised(lub.counts, lub.frames, 100, v), g_euler = normalised(euler.counts, euler.frames, 100, v);
    std::printf("r        U/kT     g MC    g drag  g lub   g Euler\n");
    for (int b = 0; b < bins; ++b) {
        const double r = r_lo + (b + 0.5) * bin;
        const auto k = static_cast<std::size_t>(b);
        std::printf("%.3f  %7.3f  %6.3f  %6.3f  %6.3f  %6.3f\n", r, pair_potential(r), g_mc[k], g_drag[k], g_lub[k],
                    g_euler[k]);
    }
    // The first shell: r in [2.1, 2.3), where g peaks.
    const auto [m_mc, e_mc] = shell(mc, 2, 6);
    const auto [m_drag, e_drag] = shell(drag, 2, 6);
    const auto [m_lub, e_lub] = shell(lub, 2, 6);
    const auto [m_euler, e_euler] = shell(euler, 2, 6);
    std::printf("g over r in [2.1, 2.3): MC %.4f +- %.4f, drag %.4f +- %.4f, lubrication %.4f +- %.4f, Euler %.4f +- %.4f\n",
                m_mc, e_mc, m_drag, e_drag, m_lub, e_lub, m_euler, e_euler);

    // Barker-Henderson diameter d = int (1 - exp(-U)) dr and the cavity function there.
    double d = 0;
    for (int k = 0; k < 300000; ++k) {
        const double r = (k + 0.5) * 1e-5;
        d += (1 - std::exp(-pair_potential(r))) * 1e-5;
    }
    const double phi_eff = 0.3 * std::pow(d / 2, 3);
    const double cs = (1 - phi_eff / 2) / std::pow(1 - phi_eff, 3);
    const auto cavity = [&](const std::vector<double>& g) {
        const double x = (d - r_lo) / bin - 0.5;   // between the centres of bins floor(x) and floor(x) + 1
        const auto b = static_cast<std::size_t>(std::floor(x));
        const double f = x - std::floor(x);
        const auto y = [&](std::size_t k) { return g[k] * std::exp(pair_potential(r_lo + (k + 0.5) * bin)); };
        return (1 - f) * y(b) + f * y(b + 1);
    };
    std::printf("Barker-Henderson d = %.4f, phi_eff %.4f: Carnahan-Starling g(d+) %.3f; y(d): MC %.3f, drag %.3f, "
                "lubrication %.3f, Euler %.3f\n",
                d, phi_eff, cs, cavity(g_mc), cavity(g_drag), cavity(g_lub), cavity(g_euler));

    EXPECT_LT(std::abs(m_drag - m_mc), 3 * std::hypot(e_drag, e_mc));
    EXPECT_LT(std::abs(m_lub - m_mc), 3 * std::hypot(e_lub, e_mc));
    EXPECT_GT(std::abs(m_euler - m_mc), 5 * std::hypot(e_euler, e_mc));
    EXPECT_NEAR(cavity(g_mc) / cs, 1.0, 0.1);
}
