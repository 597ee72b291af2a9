// cell_geometry_test.cpp: the deforming periodic cells of physics.md 3 and the cell checks of
// physics.md 13.12: Kraynik-Reinelt period and remap, Lees-Edwards shift, long-run reduction,
// wrapping, minimum image against brute force, affine field continuity, reference-frame map.
#include "engine/model/cell_geometry.hpp"
#include "engine/model/error.hpp"
#include "engine/model/flow_setup.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using components::Cell;
using components::CellKind;
using components::Flow;

Eigen::Vector3d uniform_in_cell(const Cell& cell, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(0.0, 1.0);
    return cell.basis * Eigen::Vector3d(u(rng), u(rng), u(rng));
}

Eigen::Vector3d uniform_in_ball(double radius, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (;;) {
        const Eigen::Vector3d v(u(rng), u(rng), u(rng));
        if (v.squaredNorm() <= 1.0) return radius * v;
    }
}

// Inside the primary cell: the rectangle for Lees-Edwards (physics.md 3.2), fractional
// coordinates in [0, 1) for Kraynik-Reinelt (3.3).
bool inside(const Cell& cell, const Eigen::Vector3d& x)
{
    if (cell.kind == CellKind::lees_edwards)
        return x.x() >= 0 && x.x() < cell.lx && x.y() >= 0 && x.y() < cell.ly && x.z() >= 0 && x.z() < cell.lz;
    const Eigen::Vector3d f = model::fractional(cell, x);
    return (f.array() >= 0.0).all() && (f.array() < 1.0).all();
}

Flow shear_with_rate(double rate)
{
    Flow flow = model::make_shear_flow();
    flow.grad_u *= 2.0 * rate;   // make_shear_flow has du_x/dy = 1
    return flow;
}

}  // namespace

TEST(CellGeometry, MagicAngleAndPeriodStrainMatchTheirFormulas)
{
    const double s5 = std::sqrt(5.0);
    EXPECT_NEAR(model::kr_magic_angle, std::atan((s5 - 1) / 2), 1e-15);
    EXPECT_NEAR(model::kr_magic_angle, 0.5 * std::atan(2.0), 1e-15);
    EXPECT_NEAR(std::cos(model::kr_magic_angle), 0.8506508084, 1e-10);
    EXPECT_NEAR(std::sin(model::kr_magic_angle), 0.5257311121, 1e-10);
    EXPECT_NEAR(model::kr_magic_angle * 180 / M_PI, 31.7174744, 1e-7);
    EXPECT_NEAR(model::kr_period_strain, std::log((3 + s5) / 2), 1e-15);
    EXPECT_NEAR(model::kr_period_strain, 2 * std::log((1 + s5) / 2), 1e-15);
    EXPECT_NEAR(model::kr_period_strain, std::acosh(1.5), 1e-15);
    EXPECT_NEAR(2 * model::kr_period_strain, 1.9248473002, 1e-10);
    EXPECT_NEAR(std::exp(model::kr_period_strain) + std::exp(-model::kr_period_strain), 3.0, 1e-14);
}

TEST(CellGeometry, KraynikReineltBasisAfterOnePeriodIsInitialTimesM)
{
    const Flow flow = model::make_extension_flow();
    Cell cell = model::make_cell(CellKind::kraynik_reinelt, 12.0, 12.0, 3.0);
    const Eigen::Matrix3d b0 = cell.basis;
    const double period = model::kr_period_strain / flow.eps_dot;
    const int steps = 1000;
    for (int s = 0; s < steps; ++s) model::advance_cell(cell, flow, period / steps);

    ASSERT_TRUE(model::remap_due(cell));
    EXPECT_EQ(cell.eps_since_remap, model::kr_period_strain);   // snapped
    const Eigen::Vector3d l1 = 2 * b0.col(0) - b0.col(1);
    const Eigen::Vector3d l2 = -b0.col(0) + b0.col(1);
    EXPECT_LT((cell.basis.col(0) - l1).norm(), 1e-12 * l1.norm());
    EXPECT_LT((cell.basis.col(1) - l2).norm(), 1e-12 * l2.norm());
    EXPECT_EQ(cell.basis.col(2), b0.col(2));
    EXPECT_NEAR(cell.basis.determinant(), cell.volume(), 1e-12 * cell.volume());

    model::remap_cell(cell);
    EXPECT_EQ(cell.eps_since_remap, 0.0);
    EXPECT_EQ(cell.remaps, 1);
    EXPECT_EQ(cell.basis, b0);
}

TEST(CellGeometry, InitialKraynikReineltLatticeIsTheSquareTiltedByTheMagicAngle)
{
    const double l = 7.0;
    const Cell cell = model::make_cell(CellKind::kraynik_reinelt, l, l, 2.0);
    const double c = std::cos(model::kr_magic_angle), s = std::sin(model::kr_magic_angle);
    EXPECT_LT((cell.basis.col(0) - Eigen::Vector3d(l * c, l * s, 0)).norm(), 1e-14 * l);
    EXPECT_LT((cell.basis.col(1) - Eigen::Vector3d(-l * s, l * c, 0)).norm(), 1e-14 * l);
    EXPECT_THROW(model::make_cell(CellKind::kraynik_reinelt, 7.0, 6.0, 2.0), model::Error);
    EXPECT_THROW(model::make_cell(CellKind::lees_edwards, 7.0, 0.0, 2.0), model::Error);
}

TEST(CellGeometry, ShortestKraynikReineltLatticeVectorOverAPeriodIsAbout0p9457L)
{
    const Flow flow = model::make_extension_flow();
    const double l = 10.0;
    double best = std::numeric_limits<double>::infinity(), at = -1;
    for (int k = 0; k <= 2000; ++k) {
        Cell cell = model::make_cell(CellKind::kraynik_reinelt, l, l, 100.0);
        const double eps = model::kr_period_strain * k / 2000.0;
        model::advance_cell(cell, flow, eps / flow.eps_dot);
        const double s = model::shortest_lattice_vector(cell);
        if (s < best) best = s, at = eps;
    }
    // The lattices at eps and eps_p - eps are mirror images: two equal minima, 0.24 and 0.72.
    EXPECT_NEAR(best / l, 0.9457, 1e-4);
    EXPECT_TRUE(std::abs(at - 0.72) < 0.01 || std::abs(at - (model::kr_period_strain - 0.72)) < 0.01) << at;
}

TEST(CellGeometry, KraynikReineltLatticeStaysReducedOverTenThousandPeriods)
{
    const Flow flow = model::make_extension_flow();
    Cell cell = model::make_cell(CellKind::kraynik_reinelt, 10.0, 10.0, 4.0);
    const Eigen::Matrix3d b0 = cell.basis;
    const double volume = cell.volume();
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> far(-50.0, 50.0);
    double worst_volume = 0;
    const int periods = 10000;
    for (int p = 0; p < periods; ++p) {
        // Steps of 0.3 plus the clipped one that lands on the period strain.
        while (!model::remap_due(cell)) {
            model::advance_cell(cell, flow, std::min(0.3, model::strain_to_remap(cell, flow)));
            worst_volume = std::max(worst_volume, std::abs(cell.basis.determinant() - volume));
            if (p % 1000 == 0) {
                const Eigen::Vector3d x(far(rng), far(rng), far(rng));
                const Eigen::Vector3d w = model::wrap(cell, x);
                EXPECT_TRUE(inside(cell, w)) << "period " << p;
                const Eigen::Vector3d m = model::fractional(cell, x - w);
                EXPECT_LT((m - m.array().round().matrix()).norm(), 1e-9);   // moved by a lattice vector
            }
        }
        model::remap_cell(cell);
    }
    EXPECT_EQ(cell.remaps, periods);
    EXPECT_EQ(cell.eps_since_remap, 0.0);
    EXPECT_LT((cell.basis - b0).norm(), 1e-12 * b0.norm());
    EXPECT_LT(worst_volume, 1e-12 * volume);
    for (int k = 0; k < 1000; ++k) EXPECT_TRUE(inside(cell, model::wrap(cell, uniform_in_cell(cell, rng) * 3.7)));
}

TEST(CellGeometry, LeesEdwardsShiftStaysInRangeOverStrainTenThousand)
{
    for (const double rate : {1.0, -1.0}) {
        const Flow flow = shear_with_rate(rate);
        Cell cell = model::make_cell(CellKind::lees_edwards, 10.0, 8.0, 4.0);
        const double volume = cell.volume();
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> far(-60.0, 60.0);
        const double dt = 0.01;
        const int steps = 1000000;   // strain 10^4
        bool shift_ok = true, basis_ok = true;
        for (int s = 0; s < steps; ++s) {
            model::advance_cell(cell, flow, dt);
            shift_ok = shift_ok && cell.shift >= 0 && cell.shift < cell.lx;
            basis_ok = basis_ok && cell.basis(0, 0) == cell.lx && cell.basis(0, 1) == cell.shift &&
                       cell.basis(1, 1) == cell.ly && cell.basis(2, 2) == cell.lz &&
                       cell.basis(1, 0) == 0 && std::abs(cell.basis.determinant() - volume) < 1e-12 * volume;
            if (s % 100000 == 0) {
                const Eigen::Vector3d x(far(rng), far(rng), far(rng));
                EXPECT_TRUE(inside(cell, model::wrap(cell, x)));
            }
        }
        EXPECT_TRUE(shift_ok) << "rate " << rate;
        EXPECT_TRUE(basis_ok) << "rate " << rate;
        for (int k = 0; k < 1000; ++k) {
            const Eigen::Vector3d x(far(rng), far(rng), far(rng));
            EXPECT_TRUE(inside(cell, model::wrap(cell, x)));
        }
    }
}

TEST(CellGeometry, LeesEdwardsShiftReturnsToZeroAfterStrainLxOverLy)
{
    const Flow flow = model::make_shear_flow();
    Cell cell = model::make_cell(CellKind::lees_edwards, 12.0, 8.0, 4.0);
    const double strain = cell.lx / cell.ly;
    const int steps = 1000;
    for (int s = 0; s < steps; ++s) model::advance_cell(cell, flow, strain / steps);
    // Round-off may leave the shift just below Lx, the same lattice as 0.
    EXPECT_LT(std::min(cell.shift, cell.lx - cell.shift), 1e-10 * cell.lx);
    EXPECT_GE(cell.shift, 0.0);
    EXPECT_LT(cell.shift, cell.lx);

    Cell once = model::make_cell(CellKind::lees_edwards, 12.0, 8.0, 4.0);
    model::advance_cell(once, flow, strain);
    EXPECT_LT(std::min(once.shift, once.lx - once.shift), 1e-12 * once.lx);
    model::advance_cell(once, flow, 0.25);
    EXPECT_NEAR(once.shift, 2.0, 1e-12);
}

TEST(CellGeometry, LeesEdwardsShiftStaysBelowLxWhenANegativeStepEndsJustBelowZero)
{
    const Flow flow = shear_with_rate(-1.0);
    Cell cell = model::make_cell(CellKind::lees_edwards, 10.0, 8.0, 4.0);
    cell.shift = 1e-17;
    model::advance_cell(cell, flow, 2e-17 / cell.ly);
    EXPECT_GE(cell.shift, 0.0);
    EXPECT_LT(cell.shift, cell.lx);
}

TEST(CellGeometry, MinimumImageEqualsBruteForceSearch)
{
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::uniform_int_distribution<int> offset(-3, 3);
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        const Flow flow = kind == CellKind::lees_edwards ? model::make_shear_flow() : model::make_extension_flow();
        for (const double lz : {10.0, 2.5}) {
            for (int strain = 0; strain < 200; ++strain) {
                Cell cell = model::make_cell(kind, 10.0, 10.0, lz);
                const double period = kind == CellKind::lees_edwards ? cell.lx / cell.ly
                                                                     : model::kr_period_strain / flow.eps_dot;
                // Random strain over the period, and the period end itself (before the remap).
                model::advance_cell(cell, flow, strain == 0 ? period : u01(rng) * period);
                const double safe = 0.45 * std::min(cell.lx, lz);
                for (int t = 0; t < 100; ++t) {
                    const Eigen::Vector3d xi = uniform_in_cell(cell, rng);
                    const Eigen::Vector3d sep = uniform_in_ball(safe, rng);
                    const Eigen::Vector3d wi = model::wrap(cell, xi), wj = model::wrap(cell, xi + sep);
                    const Eigen::Vector3d d = wj - wi;

                    // Brute force over 5 x 5 x 3 images of the in-cell difference.
                    Eigen::Vector3d best = d;
                    for (int m1 = -2; m1 <= 2; ++m1)
                        for (int m2 = -2; m2 <= 2; ++m2)
                            for (int m3 = -1; m3 <= 1; ++m3) {
                                const Eigen::Vector3d c = d + cell.basis * Eigen::Vector3d(m1, m2, m3);
                                if (c.squaredNorm() < best.squaredNorm()) best = c;
                            }
                    ASSERT_LT((best - sep).norm(), 1e-9);

                    // The fast path from an arbitrary image of j.
                    const Eigen::Vector3d n(offset(rng), offset(rng), offset(rng));
                    const Eigen::Vector3d d_far = d + cell.basis * n;
                    const auto image = model::minimum_image(cell, d_far);
                    ASSERT_LT((image.r - best).norm(), 1e-9)
                        << "kind " << int(kind) << " eps " << cell.eps_since_remap << " shift " << cell.shift;
                    EXPECT_LT((image.r - (d_far + image.shift)).norm(), 1e-12 * (1 + d_far.norm()));
                    const Eigen::Vector3d m = model::fractional(cell, image.shift);
                    EXPECT_LT((m - m.array().round().matrix()).norm(), 1e-9);
                }
            }
        }
    }
}

TEST(CellGeometry, AffineFieldIsContinuousAcrossTheBoundary)
{
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::uniform_int_distribution<int> offset(-2, 2);
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        const Flow flow = kind == CellKind::lees_edwards ? model::make_shear_flow() : model::make_extension_flow();
        int crossings = 0;
        for (int k = 0; k < 50; ++k) {
            Cell cell = model::make_cell(kind, 9.0, 9.0, 3.0);
            model::advance_cell(cell, flow, 0.05 + 1.8 * u01(rng));
            // A pair's affine relative velocity L r, with r the minimum image of the wrapped
            // positions, does not jump when one of the two crosses the boundary and is wrapped
            // (with the Lees-Edwards offset or the tilted Kraynik-Reinelt lattice): moving j by d
            // changes L r by L d only.
            for (int t = 0; t < 40; ++t) {
                const Eigen::Vector3d xi = uniform_in_cell(cell, rng);
                const Eigen::Vector3d xj = model::wrap(cell, xi + Eigen::Vector3d(1.5, -1.0, 0.5));
                const Eigen::Vector3d d(0.9 * (u01(rng) - 0.5), 0.9 * (u01(rng) - 0.5), 0.9 * (u01(rng) - 0.5));
                const Eigen::Vector3d wi = model::wrap(cell, xi), wj = model::wrap(cell, xj + d);
                crossings += (wj - (xj + d)).norm() > 1.0;
                const Eigen::Vector3d r0 = model::minimum_image(cell, xj - wi).r;
                const Eigen::Vector3d r1 = model::minimum_image(cell, wj - wi).r;
                ASSERT_LT((r0 - Eigen::Vector3d(1.5, -1.0, 0.5)).norm(), 1e-9);
                EXPECT_LT((flow.grad_u * (r1 - r0) - flow.grad_u * d).norm(), 1e-9);
            }
            // ... and the lattice vectors move with that field: dL_k/dt = L L_k.
            const double h = 1e-6;
            Cell before = cell, after = cell;
            if (kind == CellKind::kraynik_reinelt && cell.eps_since_remap < h) continue;
            model::advance_cell(before, flow, -h);
            model::advance_cell(after, flow, h);
            if (kind == CellKind::lees_edwards && std::abs(after.shift - before.shift) > 1.0) continue;
            const Eigen::Matrix3d rate = (after.basis - before.basis) / (2 * h);
            EXPECT_LT((rate - flow.grad_u * cell.basis).norm(), 1e-6 * cell.basis.norm());
        }
        EXPECT_GT(crossings, 100) << "j must often be wrapped across a face for the test to mean something";
    }
}

TEST(CellGeometry, FromReferenceFrameMapsTheReferenceConfigurationWithoutOverlaps)
{
    // Plain parse of the reference file ('#' comments, "Lx Ly Lz", then "x y z radius").
    std::ifstream in(SUSPFLOW_REFERENCE_DIR "/conf_N500_phi054.txt");
    ASSERT_TRUE(in.good());
    std::vector<double> numbers;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        double v;
        while (fields >> v) numbers.push_back(v);
    }
    ASSERT_EQ(numbers.size(), 3u + 4u * 500u);
    const double lx = numbers[0], ly = numbers[1], lz = numbers[2];
    const std::size_t n = 500;
    std::vector<Eigen::Vector3d> x(n);
    for (std::size_t k = 0; k < n; ++k) {
        x[k] = Eigen::Vector3d(numbers[3 + 4 * k], numbers[4 + 4 * k], numbers[5 + 4 * k]);
        ASSERT_EQ(numbers[6 + 4 * k], 1.0);
    }

    const Cell box = model::make_cell(CellKind::lees_edwards, lx, ly, lz);
    const Cell kr = model::make_cell(CellKind::kraynik_reinelt, lx, ly, lz);
    std::vector<Eigen::Vector3d> y(n);
    for (std::size_t k = 0; k < n; ++k) {
        y[k] = model::from_reference_frame(kr, x[k]);
        EXPECT_TRUE(inside(kr, y[k]));
    }

    // Pair distances (within the range where the minimum image is exact) are preserved.
    const double safe = 0.45 * std::min(lx, lz);
    double min_box = std::numeric_limits<double>::infinity(), min_kr = min_box, worst = 0;
    int compared = 0;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const double d_box = model::minimum_image(box, x[j] - x[i]).r.norm();
            const double d_kr = model::minimum_image(kr, y[j] - y[i]).r.norm();
            min_box = std::min(min_box, d_box);
            min_kr = std::min(min_kr, d_kr);
            if (std::min(d_box, d_kr) < safe) {
                worst = std::max(worst, std::abs(d_box - d_kr));
                ++compared;
            }
        }
    EXPECT_GT(compared, 1000);
    EXPECT_LT(worst, 1e-10);
    EXPECT_GT(min_kr, 2.0);
    EXPECT_NEAR(min_box - 2.0, 0.010075, 1e-6);
    EXPECT_NEAR(min_kr, min_box, 1e-10);
}
