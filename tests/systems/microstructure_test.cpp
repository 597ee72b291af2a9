// microstructure_test.cpp: the observables of physics.md 11.
// Uniform random points give g(r1, r2) = 1 within the counting error in every bin, in
// sheared and extended cells and with a window wider than half the cell (periodic images);
// a simple cubic lattice gives peaks exactly at the lattice distances; g_c(theta) of
// constructed pairs lands in the bins of their angles with the stated normalisation; the
// layer order is 1 on lattice planes and small for random points.
#include "engine/model/cell_geometry.hpp"
#include "engine/model/flow_setup.hpp"
#include "systems/microstructure.hpp"
#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace {

using components::CellKind;
using Vec3 = Eigen::Vector3d;

struct Box {
    components::Cell cell;
    components::Flow flow;
};

// A sheared (LE shift 3.7 a) or extended (mid-period KR) cell of edges l, l, lz.
Box deformed_box(CellKind kind, double l, double lz)
{
    Box b{model::make_cell(kind, l, l, lz),
          kind == CellKind::lees_edwards ? model::make_shear_flow() : model::make_extension_flow()};
    const double dt = kind == CellKind::lees_edwards ? 3.7 / l : 0.45 * model::kr_period_strain / b.flow.eps_dot;
    model::advance_cell(b.cell, b.flow, dt);
    return b;
}

components::Particles uniform_points(const components::Cell& cell, int n, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    components::Particles p;
    p.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) p.position.col(k) = cell.basis * Vec3(u(rng), u(rng), u(rng));
    return p;
}

TEST(Microstructure, UniformRandomPointsGiveGEqualToOneWithinThreeSigmaInEveryBin)
{
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        SCOPED_TRACE(kind == CellKind::lees_edwards ? "sheared cell" : "extended cell");
        const Box box = deformed_box(kind, 10.0, 10.0);
        components::Microstructure coarse, fine;   // fine: the default grid, window wider than half the cell
        coarse.bin = 1.0;
        coarse.range = 3.0;
        std::mt19937_64 rng(kind == CellKind::lees_edwards ? 7 : 8);
        const int n = 400, frames = 100;
        for (int f = 0; f < frames; ++f) {
            const auto points = uniform_points(box.cell, n, rng);
            systems::accumulate_pair_distribution(points, box.cell, box.flow, coarse);
            systems::accumulate_pair_distribution(points, box.cell, box.flow, fine);
        }
        // Expected ordered pairs per bin: frames N (N - 1) / V bin^2 (2 slice); Poisson error.
        auto expected = [&](const components::Microstructure& m) {
            return frames * n * (n - 1.0) / box.cell.volume() * m.bin * m.bin * 2.0 * m.slice;
        };
        const double e = expected(coarse);
        ASSERT_GT(e, 1000.0);
        double worst = 0;
        for (const auto& counts : {coarse.lab, coarse.principal})
            for (const auto c : counts) {
                const double z = (static_cast<double>(c) - e) / std::sqrt(e);
                EXPECT_LT(std::abs(z), 3.0);
                worst = std::max(worst, std::abs(z));
            }
        // The fine grid (57600 bins of 2 counts each on average): chi-square per bin near 1.
        const double ef = expected(fine);
        double chi2 = 0, total = 0;
        for (const auto c : fine.lab) {
            chi2 += (static_cast<double>(c) - ef) * (static_cast<double>(c) - ef) / ef;
            total += static_cast<double>(c);
        }
        const double dof = static_cast<double>(fine.lab.size());
        EXPECT_NEAR(chi2 / dof, 1.0, 5.0 * std::sqrt(2.0 / dof));
        EXPECT_NEAR(total / (ef * dof), 1.0, 5.0 / std::sqrt(ef * dof));
        RecordProperty(kind == CellKind::lees_edwards ? "shear_worst_z_chi2" : "extension_worst_z_chi2",
                       test_support::sci(worst) + " " + test_support::sci(chi2 / dof));
    }
}

TEST(Microstructure, SimpleCubicLatticeGivesPeaksExactlyAtTheLatticeDistances)
{
    const double b = 2.5;
    const int cells = 4;
    const components::Cell cell = model::make_cell(CellKind::lees_edwards, b * cells, b * cells, b * cells);
    const components::Flow flow = model::make_shear_flow();
    components::Particles p;
    p.resize(cells * cells * cells);
    int k = 0;
    for (int x = 0; x < cells; ++x)
        for (int y = 0; y < cells; ++y)
            for (int z = 0; z < cells; ++z) p.position.col(k++) = b * Vec3(x, y, z) + Vec3(0.01, 0.02, 0.03);
    components::Microstructure m;
    systems::accumulate_pair_distribution(p, cell, flow, m);
    const int nb = m.bins_per_axis();
    auto count_at = [&](double r1, double r2) {
        const int c = static_cast<int>(std::floor((r1 + m.range) / m.bin));
        const int r = static_cast<int>(std::floor((r2 + m.range) / m.bin));
        return m.lab[static_cast<std::size_t>(r * nb + c)];
    };
    // Each particle sees the lattice points (m b, n b) of its own layer, |m|, |n| <= 2, but itself.
    std::uint64_t total = 0;
    for (const auto c : m.lab) total += c;
    EXPECT_EQ(total, static_cast<std::uint64_t>(p.size()) * 24u);
    const auto each = static_cast<std::uint64_t>(p.size());
    EXPECT_EQ(count_at(b + 0.01, 0.01), each);
    EXPECT_EQ(count_at(-b + 0.01, b + 0.01), each);
    EXPECT_EQ(count_at(2 * b + 0.01, -2 * b + 0.01), each);
    EXPECT_EQ(count_at(0.5 * b, 0.5 * b), 0u);
    EXPECT_EQ(count_at(0.01, 0.01), 0u);   // no self pairs
    // In g units the peak is the bin's share of the lattice density, far above 1.
    const double g_peak = static_cast<double>(each) / (m.density_sum * m.bin * m.bin * 2.0 * m.slice);
    EXPECT_GT(g_peak, 100.0);
}

TEST(Microstructure, ContactAnglesOfConstructedPairsLandInTheirBinsWithPerParticleNormalisation)
{
    components::Flow flow = model::make_extension_flow();
    const double tilt = 0.3;   // d1, d2 rotated in the plane: angles are measured from d1
    flow.d1 = Vec3(std::cos(tilt), std::sin(tilt), 0);
    flow.d2 = Vec3(-std::sin(tilt), std::cos(tilt), 0);
    const std::vector<double> degrees = {2.5, 32.5, 92.5, -117.5, 177.5};
    components::Pairs pairs;
    pairs.resize(degrees.size() + 1);
    Eigen::VectorXd radius = Eigen::VectorXd::Ones(12);
    radius[10] = 1.4;
    for (std::size_t q = 0; q < pairs.size(); ++q) {
        const bool far = q == degrees.size();   // beyond the near-contact range: not counted
        const double th = (far ? 10.0 : degrees[q]) * std::numbers::pi / 180.0;
        pairs.i[q] = static_cast<int>(q);
        pairs.j[q] = 10;
        const double dist = (far ? 1.02 : 1.005) * 2.4;
        pairs.r.col(static_cast<Eigen::Index>(q)) = dist * (std::cos(th) * flow.d1 + std::sin(th) * flow.d2) + Vec3(0, 0, 0.05);
        pairs.distance[q] = pairs.r.col(static_cast<Eigen::Index>(q)).norm();
    }
    components::Microstructure m;
    systems::accumulate_contact_angles(pairs, radius, flow, m);
    ASSERT_EQ(m.angles.size(), 72u);
    auto bin_of = [](double deg) { return static_cast<std::size_t>(std::floor((deg + 180.0) / 5.0)); };
    std::vector<std::uint64_t> expected(72, 0);
    for (const double d : degrees) {
        ++expected[bin_of(d)];
        ++expected[bin_of(d > 0 ? d - 180.0 : d + 180.0)];
    }
    EXPECT_EQ(m.angles, expected);
}

// Particles displaced along q so that q . x is a multiple of 2 pi: on lattice planes.
components::Particles on_planes(const components::Cell& cell, const Vec3& q, int n, std::mt19937_64& rng)
{
    auto p = uniform_points(cell, n, rng);
    for (int k = 0; k < n; ++k) {
        const double phase = q.dot(p.position.col(k));
        const double target = 2.0 * std::numbers::pi * std::round(phase / (2.0 * std::numbers::pi));
        p.position.col(k) += (target - phase) / q.squaredNorm() * q;
    }
    return p;
}

TEST(Microstructure, LayerOrderIsOneOnLatticePlanesAndSmallForRandomPoints)
{
    std::mt19937_64 rng(3);
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        SCOPED_TRACE(kind == CellKind::lees_edwards ? "sheared cell" : "extended cell");
        const Box box = deformed_box(kind, 20.0, 8.0);
        const Vec3 g1 = 2.0 * std::numbers::pi * box.cell.basis_inverse.row(0).transpose();
        const Vec3 g2 = 2.0 * std::numbers::pi * box.cell.basis_inverse.row(1).transpose();
        // A reciprocal vector of the cell with a layer spacing of about 2a.
        Vec3 q = Vec3::Zero();
        for (int h = 0; h <= 12 && q.isZero(); ++h)
            for (int k = -12; k <= 12; ++k) {
                const Vec3 c = h * g1 + k * g2;
                const double spacing = 2.0 * std::numbers::pi / c.norm();
                if ((h > 0 || k > 0) && spacing > 1.8 && spacing < 2.2) {
                    q = c;
                    break;
                }
            }
        ASSERT_FALSE(q.isZero());
        const auto layered = on_planes(box.cell, q, 500, rng);
        EXPECT_NEAR(systems::layer_order(layered, box.cell), 1.0, 1e-9);
        const auto random = uniform_points(box.cell, 500, rng);
        const double disorder = systems::layer_order(random, box.cell);
        EXPECT_LT(disorder, 0.25);
        // Layered planes normal to y (the gradient direction) under shear.
        if (kind == CellKind::lees_edwards) {
            auto y_layers = random;
            for (int k = 0; k < 500; ++k) y_layers.position(1, k) = 2.0 * std::floor(y_layers.position(1, k) / 2.0);
            EXPECT_NEAR(systems::layer_order(y_layers, box.cell), 1.0, 1e-9);
        }
        RecordProperty(kind == CellKind::lees_edwards ? "shear_random_order" : "extension_random_order",
                       test_support::sci(disorder));
    }
}

}  // namespace
