// affine_motion_test.cpp: 1000 steps of pure affine motion (cell advanced, KR remap landed
// exactly, x += L x dt, wrap, Neighbours) give bitwise identical positions and pair lists on
// 1 and 2 TBB threads, in simple shear and in planar extension (style.md 5).
#include "systems/neighbours.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/model/flow_setup.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace {

using components::CellKind;

struct Trajectory {
    Eigen::Matrix3Xd position;
    std::vector<std::int32_t> i, j;
    Eigen::Matrix3Xd r;
    std::uint64_t rebuilds = 0;
    std::int64_t remaps = 0;
};

Trajectory run(CellKind kind, int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    const std::size_t n = 2000;
    const double phi = 0.55;
    const double l = std::cbrt(n * 4.0 / 3.0 * M_PI / phi / 0.4);
    components::World w;
    w.cell = model::make_cell(kind, l, l, 0.4 * l);
    w.flow = kind == CellKind::lees_edwards ? model::make_shear_flow() : model::make_extension_flow();
    w.particles.resize(n);
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t q = 0; q < n; ++q)
        w.particles.position.col(static_cast<Eigen::Index>(q)) = w.cell.basis * Eigen::Vector3d(u(rng), u(rng), u(rng));

    systems::Neighbours nbrs;
    const double dt = 2.5e-3;   // 1000 steps: strain 2.5, KR eps 1.25 > eps_p
    auto& x = w.particles.position;
    for (int step = 0; step < 1000; ++step) {
        const double h = std::min(dt, model::strain_to_remap(w.cell, w.flow));
        model::advance_cell(w.cell, w.flow, h);
        for (Eigen::Index q = 0; q < x.cols(); ++q) x.col(q) += h * (w.flow.grad_u * x.col(q));
        if (model::remap_due(w.cell)) model::remap_cell(w.cell);
        for (Eigen::Index q = 0; q < x.cols(); ++q) x.col(q) = model::wrap(w.cell, x.col(q));
        nbrs(w);
    }
    return {x, w.pairs.i, w.pairs.j, w.pairs.r, w.neighbours.rebuilds, w.cell.remaps};
}

bool same_bits(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b)
{
    return a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST(AffineMotion, PairListAndPositionsBitwiseIdenticalWithOneAndTwoThreadsAfter1000Steps)
{
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        SCOPED_TRACE(kind == CellKind::lees_edwards ? "shear" : "extension");
        const Trajectory one = run(kind, 1);
        const Trajectory two = run(kind, 2);
        EXPECT_TRUE(same_bits(one.position, two.position));
        EXPECT_EQ(one.i, two.i);
        EXPECT_EQ(one.j, two.j);
        EXPECT_TRUE(same_bits(one.r, two.r));
        EXPECT_EQ(one.rebuilds, two.rebuilds);
        EXPECT_GT(one.i.size(), 0u);
        EXPECT_GT(one.rebuilds, 1u);
        EXPECT_EQ(one.remaps, kind == CellKind::kraynik_reinelt ? 1 : 0);
    }
}
