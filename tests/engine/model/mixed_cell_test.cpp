// mixed_cell_test.cpp: the generalised Kraynik-Reinelt cell of physics.md 3.4 for mixed planar
// flows, 0 <= beta3 < 1: the period maps the lattice onto itself times the KR matrix M, long
// runs stay reduced and keep their volume, beta3 = 0 is the KR cell, the lattice is carried by
// the flow (images move with the affine field), and the minimum image equals a brute-force
// search far beyond the reduced cell.
#include "engine/model/cell_geometry.hpp"
#include "engine/model/flow_setup.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace {

using components::Cell;
using components::CellKind;

const double betas[] = {0.2, 0.5, 0.9, 0.99};

Eigen::Matrix2d in_plane(const Eigen::Matrix3d& b) { return b.topLeftCorner<2, 2>(); }

// A mixed cell of flow-plane area 12 x 12 a^2, starting from its rectangle.
Cell mixed_cell(double beta, double lz)
{
    const double ratio = model::mixed_aspect(beta);
    return model::make_cell(CellKind::mixed, 12.0 * std::sqrt(ratio), 12.0 / std::sqrt(ratio), lz, beta);
}

}  // namespace

TEST(MixedCell, OnePeriodMapsTheLatticeOntoItselfTimesTheKraynikReineltMatrix)
{
    Eigen::Matrix2d m;
    m << 2, -1, -1, 1;
    for (const double beta : betas) {
        SCOPED_TRACE("beta3 " + std::to_string(beta));
        const auto flow = model::make_mixed_flow(beta);
        Cell cell = mixed_cell(beta, 4.0);
        const Eigen::Matrix3d b0 = cell.basis;
        const double period = model::period_strain(cell) / flow.eps_dot;
        EXPECT_NEAR(model::period_strain(cell), model::kr_period_strain / std::sqrt(1 - beta * beta), 1e-15);
        const int steps = 997;
        for (int s = 0; s < steps; ++s) model::advance_cell(cell, flow, period / steps);
        ASSERT_TRUE(model::remap_due(cell));
        const double scale = in_plane(b0).cwiseAbs().maxCoeff();
        EXPECT_LT((in_plane(cell.basis) - in_plane(b0) * m).cwiseAbs().maxCoeff(), 1e-12 * scale);
        EXPECT_EQ(cell.basis.col(2), b0.col(2));
        EXPECT_NEAR(std::abs(cell.basis.determinant()), cell.volume(), 1e-12 * cell.volume());
        model::remap_cell(cell);
        EXPECT_EQ(cell.basis, b0);
        EXPECT_EQ(cell.eps_since_remap, 0.0);
    }
}

TEST(MixedCell, AThousandPeriodsKeepTheVolumeAndTheShortestVectorOfThePeriod)
{
    for (const double beta : betas) {
        SCOPED_TRACE("beta3 " + std::to_string(beta));
        const auto flow = model::make_mixed_flow(beta);
        Cell cell = mixed_cell(beta, 100.0);   // Lz out of the way
        const double period = model::period_strain(cell) / flow.eps_dot;
        // The shortest in-plane lattice vector over the first period, then over the thousandth.
        auto shortest_over_period = [&] {
            double least = std::numeric_limits<double>::infinity();
            for (int s = 0; s < 200; ++s) {
                model::advance_cell(cell, flow, period / 200);
                least = std::min(least, model::shortest_lattice_vector(cell));
                EXPECT_NEAR(std::abs(cell.basis.determinant()), cell.volume(), 1e-11 * cell.volume());
            }
            EXPECT_TRUE(model::remap_due(cell));
            model::remap_cell(cell);
            return least;
        };
        const double first = shortest_over_period();
        for (int p = 1; p < 999; ++p) {
            model::advance_cell(cell, flow, period);
            ASSERT_TRUE(model::remap_due(cell)) << p;
            model::remap_cell(cell);
        }
        EXPECT_EQ(cell.remaps, 999);
        EXPECT_NEAR(shortest_over_period(), first, 1e-12 * first);
        EXPECT_GT(first, 0.2 * 12.0);
        RecordProperty("shortest_over_L_beta3_" + std::to_string(beta), std::to_string(first / 12.0));
    }
}

TEST(MixedCell, BetaZeroIsTheKraynikReineltCellAndFlow)
{
    const auto kr_flow = model::make_extension_flow(), mixed_flow = model::make_mixed_flow(0.0);
    EXPECT_EQ(mixed_flow.grad_u, kr_flow.grad_u);
    Cell kr = model::make_cell(CellKind::kraynik_reinelt, 12.0, 12.0, 4.0);
    Cell mixed = mixed_cell(0.0, 4.0);
    EXPECT_EQ(model::period_strain(mixed), model::kr_period_strain);
    for (int s = 0; s < 40; ++s) {
        EXPECT_EQ(mixed.basis, kr.basis) << s;   // bitwise: a beta3 = 0 run is the extension run
        model::advance_cell(kr, kr_flow, 0.05);
        model::advance_cell(mixed, mixed_flow, 0.05);
        if (model::remap_due(kr)) model::remap_cell(kr);
        if (model::remap_due(mixed)) model::remap_cell(mixed);
        EXPECT_EQ(kr.remaps, mixed.remaps);
    }
}

TEST(MixedCell, TheLatticeMovesWithTheAffineFlowSoImagesStayImages)
{
    // d/dt B = L B: a lattice vector is a material line of the imposed flow, so a particle and its
    // image keep their separation s while both move with u = L x (central differences).
    for (const double beta : betas) {
        SCOPED_TRACE("beta3 " + std::to_string(beta));
        const auto flow = model::make_mixed_flow(beta);
        for (const double at : {0.1, 0.37, 0.9}) {
            Cell minus = mixed_cell(beta, 4.0), plus = minus, mid = minus;
            const double t = at * model::period_strain(mid) / flow.eps_dot, h = 1e-5;
            model::advance_cell(minus, flow, t - h);
            model::advance_cell(mid, flow, t);
            model::advance_cell(plus, flow, t + h);
            const Eigen::Matrix3d rate = (plus.basis - minus.basis) / (2 * h);
            EXPECT_LT((rate - flow.grad_u * mid.basis).cwiseAbs().maxCoeff(), 1e-8 * mid.basis.cwiseAbs().maxCoeff());
        }
    }
}

TEST(MixedCell, MinimumImageEqualsABruteForceSearchAtRandomStrains)
{
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const double beta : {0.2, 0.5, 0.9}) {
        SCOPED_TRACE("beta3 " + std::to_string(beta));
        const auto flow = model::make_mixed_flow(beta);
        for (int trial = 0; trial < 300; ++trial) {
            Cell cell = mixed_cell(beta, 6.0);
            model::advance_cell(cell, flow, u(rng) * model::period_strain(cell) / flow.eps_dot);
            // Two points anywhere in the (skewed) primary cell.
            const Eigen::Vector3d xi = cell.basis * Eigen::Vector3d(u(rng), u(rng), u(rng));
            const Eigen::Vector3d xj = cell.basis * Eigen::Vector3d(u(rng), u(rng), u(rng));
            const Eigen::Vector3d d = xj - xi;
            const auto mi = model::minimum_image(cell, d);
            // Brute force over the images of the deformed basis itself, far beyond its 3 x 3.
            double best = std::numeric_limits<double>::infinity();
            const int k = 40;
            for (int m1 = -k; m1 <= k; ++m1)
                for (int m2 = -k; m2 <= k; ++m2)
                    for (int m3 = -1; m3 <= 1; ++m3)
                        best = std::min(best, (d + m1 * cell.basis.col(0) + m2 * cell.basis.col(1) +
                                               m3 * cell.basis.col(2)).norm());
            EXPECT_NEAR(mi.r.norm(), best, 1e-9) << trial;
            // The shift is a lattice vector: integer fractional coordinates.
            const Eigen::Vector3d f = cell.basis_inverse * mi.shift;
            EXPECT_LT((f - f.array().round().matrix()).cwiseAbs().maxCoeff(), 1e-9);
        }
    }
}

TEST(MixedCell, StartsFromARotatedRectangleSoAConfigurationMapsWithoutDistortion)
{
    for (const double beta : betas) {
        SCOPED_TRACE("beta3 " + std::to_string(beta));
        const Cell cell = mixed_cell(beta, 4.0);
        // from_reference_frame is a rotation: distances between configuration points are kept.
        const Eigen::Vector3d a(1.0, 2.0, 0.5), b(cell.lx - 0.3, 0.7, 3.1);
        const double before = (b - a).norm();
        const double after = (model::from_reference_frame(cell, b) - model::from_reference_frame(cell, a)).norm();
        EXPECT_NEAR(after, before, 1e-12 * before);
        EXPECT_NEAR(cell.basis.col(0).dot(cell.basis.col(1)), 0.0, 1e-12 * cell.lx * cell.ly);
        EXPECT_GT(cell.basis.determinant(), 0.0);
    }
    EXPECT_NEAR(model::mixed_aspect(0.0), 1.0, 1e-15);
    EXPECT_NEAR(model::mixed_aspect(0.5), 0.5447408470559056, 1e-12);   // an independent numpy evaluation
}

TEST(MixedCell, AMixedCellRefusesBetaOutsideZeroToOneAndAWrongRectangle)
{
    EXPECT_THROW(model::make_cell(CellKind::mixed, 12.0, 12.0, 4.0, 1.0), std::exception);
    EXPECT_THROW(model::make_cell(CellKind::mixed, 12.0, 12.0, 4.0, -0.1), std::exception);
    EXPECT_THROW(model::make_cell(CellKind::mixed, 12.0, 12.0, 4.0, 0.5), std::exception);
}
