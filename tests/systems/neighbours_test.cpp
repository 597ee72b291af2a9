// neighbours_test.cpp: the cell-list pair list against an O(N^2) minimum-image brute force in
// sheared and extended cells (random strains, just before the Kraynik-Reinelt remap), contact
// history carried across a rebuild, the rebuild trigger, and the Verlet guarantee over a run.
#include "systems/neighbours.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/model/error.hpp"
#include "engine/model/flow_setup.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace {

using components::CellKind;
using components::World;
using systems::Neighbours;

constexpr double phi = 0.55;

// N particles at uniform random positions (overlaps do not matter here) in a cell of
// L : L : lz_ratio L holding volume fraction phi; bidisperse: every second radius is 1.4.
// The cell is strained by `time` (within one KR period) before positions are drawn.
World random_world(CellKind kind, std::size_t n, bool bidisperse, double time, std::uint64_t seed,
                   double lz_ratio = 0.4, double beta3 = 0.5)
{
    World w;
    w.particles.resize(n);
    double solid = 0;
    for (std::size_t q = 0; q < n; ++q) {
        const bool large = bidisperse && q % 2 == 1;
        w.particles.radius[static_cast<Eigen::Index>(q)] = large ? 1.4 : 1.0;
        w.particles.species[q] = large ? 1 : 0;
        solid += 4.0 / 3.0 * M_PI * std::pow(large ? 1.4 : 1.0, 3);
    }
    const double l = std::cbrt(solid / phi / lz_ratio);
    if (kind == CellKind::mixed) {   // the same flow-plane area, in the mixed cell's starting rectangle
        const double ratio = model::mixed_aspect(beta3);
        w.cell = model::make_cell(kind, l * std::sqrt(ratio), l / std::sqrt(ratio), lz_ratio * l, beta3);
        w.flow = model::make_mixed_flow(beta3);
    } else {
        w.cell = model::make_cell(kind, l, l, lz_ratio * l);
        w.flow = kind == CellKind::lees_edwards ? model::make_shear_flow() : model::make_extension_flow();
    }
    model::advance_cell(w.cell, w.flow, time);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t q = 0; q < n; ++q) {
        const Eigen::Vector3d f(u(rng), u(rng), u(rng));
        w.particles.position.col(static_cast<Eigen::Index>(q)) = model::wrap(w.cell, w.cell.basis * f);
    }
    return w;
}

struct BrutePair {
    std::int32_t i, j;
    model::MinimumImage image;
};

// Every pair with minimum-image |r| < range(a_i, a_j) + extra, in (i, j) order.
std::vector<BrutePair> brute_force(const World& w, double extra, double h_max = 0.5)
{
    std::vector<BrutePair> out;
    const auto& x = w.particles.position;
    const auto& a = w.particles.radius;
    for (Eigen::Index i = 0; i < x.cols(); ++i)
        for (Eigen::Index j = i + 1; j < x.cols(); ++j) {
            const auto image = model::minimum_image(w.cell, x.col(j) - x.col(i));
            if (image.r.norm() < model::tracking_range(a[i], a[j], h_max) + extra)
                out.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), image});
        }
    return out;
}

void expect_matches_brute_force(const World& w, const Neighbours& nbrs, const char* what)
{
    SCOPED_TRACE(what);
    const auto expected = brute_force(w, nbrs.skin, nbrs.lub_max_gap);
    const auto& pairs = w.pairs;
    ASSERT_EQ(pairs.size(), expected.size());
    const auto& a = w.particles.radius;
    for (std::size_t p = 0; p < expected.size(); ++p) {
        const auto c = static_cast<Eigen::Index>(p);
        const auto& e = expected[p];
        ASSERT_EQ(pairs.i[p], e.i) << "pair " << p;
        ASSERT_EQ(pairs.j[p], e.j) << "pair " << p;
        const double distance = e.image.r.norm();
        const double abar = 0.5 * (a[e.i] + a[e.j]);
        EXPECT_LT((pairs.r.col(c) - e.image.r).norm(), 1e-12);
        EXPECT_LT((pairs.shift.col(c) - e.image.shift).norm(), 1e-12);
        EXPECT_LT((pairs.normal.col(c) - e.image.r / distance).norm(), 1e-12);
        EXPECT_NEAR(pairs.distance[p], distance, 1e-12);
        EXPECT_NEAR(pairs.gap[p], distance / abar - 2, 1e-12);
        EXPECT_EQ(pairs.tracked[p], distance < model::tracking_range(a[e.i], a[e.j], nbrs.lub_max_gap));
    }
}

std::uint64_t key(std::int32_t i, std::int32_t j)
{
    return (static_cast<std::uint64_t>(i) << 32) | static_cast<std::uint32_t>(j);
}

double kr_period_time() { return model::kr_period_strain / model::make_extension_flow().eps_dot; }

}  // namespace

TEST(Neighbours, TrackingRangeFollowsPhysics42)
{
    EXPECT_DOUBLE_EQ(model::tracking_range(1.0, 1.0, 0.5), 2.5);
    EXPECT_DOUBLE_EQ(model::tracking_range(1.0, 1.4, 0.5), 2.5 * 1.2);
    EXPECT_DOUBLE_EQ(model::tracking_range(1.4, 1.0, 0.5), 2.5 * 1.2);
    EXPECT_DOUBLE_EQ(model::tracking_range(1.0, 2.0, 0.5), 3.5);   // beta = 2: outside the open interval
    EXPECT_DOUBLE_EQ(model::tracking_range(2.0, 1.0, 0.5), 3.5);
    EXPECT_DOUBLE_EQ(model::tracking_range(1.0, 3.0, 0.5), 4.5);
}

TEST(Neighbours, AccessListNamesWhatItTouches)
{
    using runtime::Field;
    const auto access = Neighbours::access();
    EXPECT_EQ(access.reads, (std::vector<Field>{Field::position, Field::radius, Field::cell}));
    EXPECT_EQ(access.writes, (std::vector<Field>{Field::pair_list, Field::pair_geometry, Field::pair_state, Field::linear_system,
                                                 Field::neighbour_state}));
    EXPECT_EQ(Neighbours::name, "neighbours");
}

TEST(Neighbours, MatchesBruteForceAtRandomStrainsInBothFlows)
{
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt})
        for (const std::size_t n : {500u, 2000u})
            for (const bool bidisperse : {false, true})
                for (int trial = 0; trial < (n == 500 ? 4 : 1); ++trial) {
                    // Shear: strain up to 2 (shift wraps); extension: within one period.
                    const double t = kind == CellKind::lees_edwards ? 2.0 * u(rng) : kr_period_time() * u(rng);
                    World w = random_world(kind, n, bidisperse, t, rng());
                    Neighbours nbrs;
                    nbrs(w);
                    EXPECT_TRUE(w.neighbours.rebuilt_this_step);
                    expect_matches_brute_force(w, nbrs, kind == CellKind::lees_edwards ? "shear" : "extension");
                }
}

TEST(Neighbours, MatchesBruteForceJustBeforeTheKraynikReineltRemap)
{
    const double eps_dot = model::make_extension_flow().eps_dot;
    for (const double eps : {model::kr_period_strain - 1e-9, model::kr_period_strain})
        for (const std::size_t n : {500u, 2000u})
            for (const bool bidisperse : {false, true}) {
                World w = random_world(CellKind::kraynik_reinelt, n, bidisperse, eps / eps_dot, 17 + n);
                ASSERT_NEAR(w.cell.eps_since_remap, eps, 1e-15);
                Neighbours nbrs;
                nbrs.rebuild(w);
                expect_matches_brute_force(w, nbrs, "eps_p");
            }
}

TEST(Neighbours, MatchesBruteForceOverAKraynikReineltPeriod)
{
    for (const bool bidisperse : {false, true})
        for (int k = 0; k <= 24; ++k) {
            World w = random_world(CellKind::kraynik_reinelt, 500, bidisperse, kr_period_time() * k / 24.0, 100 + k);
            Neighbours nbrs;
            nbrs.rebuild(w);
            expect_matches_brute_force(w, nbrs, "sweep");
        }
}

TEST(Neighbours, MatchesBruteForceOverAMixedFlowPeriodAndJustBeforeItsRemap)
{
    for (const double beta : {0.2, 0.5, 0.9})
        for (const bool bidisperse : {false, true}) {
            SCOPED_TRACE("beta3 " + std::to_string(beta) + (bidisperse ? " bidisperse" : ""));
            const double eps_dot = model::make_mixed_flow(beta).eps_dot;
            const double period = model::kr_period_strain / model::mixed_kappa(beta) / eps_dot;
            for (int k = 0; k <= 13; ++k) {
                const double t = k < 13 ? period * k / 12.0 * (1 - 1e-12) : period - 1e-9;
                World w = random_world(CellKind::mixed, 500, bidisperse, t, 300 + k, 0.4, beta);
                Neighbours nbrs;
                nbrs.rebuild(w);
                expect_matches_brute_force(w, nbrs, "mixed sweep");
            }
        }
}

TEST(Neighbours, MatchesBruteForceWithOneOrTwoBinsPerAxis)
{
    // L ~ 8, Lz ~ 7: two bins per axis at most; the stencil must not visit a bin twice.
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt})
        for (const double t : {0.0, 0.3, 1.2, kr_period_time()}) {
            World w = random_world(kind, 60, false, t, 9, 0.9);
            Neighbours nbrs;
            nbrs.rebuild(w);
            expect_matches_brute_force(w, nbrs, "small");
        }
}

TEST(Neighbours, RefusesACellTooSmallForTheCutoff)
{
    World w = random_world(CellKind::lees_edwards, 30, false, 0.0, 1, 0.9);
    Neighbours nbrs;
    nbrs.skin = 0.4;   // r_c + skin = 2.9 a: both cells below are too small for it
    EXPECT_THROW(nbrs.rebuild(w), model::Error);
    World thin = random_world(CellKind::lees_edwards, 500, false, 0.0, 1, 0.2);   // Lz = 5.3 < 2 (r_c + skin)
    EXPECT_THROW(nbrs.rebuild(thin), model::Error);
}

TEST(Neighbours, AcceptsPositionsOutsideThePrimaryCell)
{
    std::mt19937_64 rng(8);
    std::uniform_int_distribution<int> offset(-3, 3);
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        World w = random_world(kind, 500, true, 0.7, 4);
        for (Eigen::Index q = 0; q < w.particles.position.cols(); ++q)
            w.particles.position.col(q) += w.cell.basis * Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
        Neighbours nbrs;
        nbrs.rebuild(w);
        expect_matches_brute_force(w, nbrs, "unwrapped");
    }
}

TEST(Neighbours, ListIsSortedAndIndexedPerParticle)
{
    World w = random_world(CellKind::kraynik_reinelt, 2000, true, 0.5, 6);
    Neighbours nbrs;
    nbrs(w);
    const auto& pairs = w.pairs;
    const auto& pp = w.particle_pairs;
    const std::size_t n = w.particles.size(), m = pairs.size();
    ASSERT_GT(m, 0u);
    for (std::size_t p = 0; p < m; ++p) {
        ASSERT_LT(pairs.i[p], pairs.j[p]);
        if (p > 0) {
            ASSERT_LT(key(pairs.i[p - 1], pairs.j[p - 1]), key(pairs.i[p], pairs.j[p]));
        }
    }
    ASSERT_EQ(pp.start.size(), n + 1);
    ASSERT_EQ(pp.start[n], static_cast<std::int32_t>(2 * m));
    std::vector<int> seen(m, 0);
    for (std::size_t q = 0; q < n; ++q)
        for (std::int32_t s = pp.start[q]; s < pp.start[q + 1]; ++s) {
            const auto p = static_cast<std::size_t>(pp.pair[s]);
            if (s > pp.start[q]) {
                ASSERT_LT(pp.pair[s - 1], pp.pair[s]);
            }
            ASSERT_EQ(pp.second[s] ? pairs.j[p] : pairs.i[p], static_cast<std::int32_t>(q));
            seen[p] += pp.second[s] ? 2 : 1;
        }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int v) { return v == 3; }));
    EXPECT_EQ(w.neighbours.rebuilds, 1u);
    EXPECT_EQ(w.linear.pattern_version, 1u);
    EXPECT_EQ(w.neighbours.position_at_build, w.particles.position);
    EXPECT_DOUBLE_EQ(w.neighbours.list_cutoff, 2.5 * 1.4 + nbrs.skin);
}

TEST(Neighbours, CarriesContactHistoryAcrossARebuild)
{
    World w = random_world(CellKind::lees_edwards, 500, true, 0.4, 12);
    Neighbours nbrs;
    nbrs(w);
    // Mark every third pair with values derived from its key.
    std::vector<std::uint64_t> marked;
    for (std::size_t p = 0; p < w.pairs.size(); p += 3) {
        const auto c = static_cast<Eigen::Index>(p);
        w.pairs.contact[p] = 1;
        w.pairs.sliding[p] = p % 2 == 0;
        w.pairs.xi.col(c) = Eigen::Vector3d(w.pairs.i[p], w.pairs.j[p], 0.25);
        marked.push_back(key(w.pairs.i[p], w.pairs.j[p]));
    }
    std::vector<std::uint64_t> before;
    for (std::size_t p = 0; p < w.pairs.size(); ++p) before.push_back(key(w.pairs.i[p], w.pairs.j[p]));

    // Move every particle a little (some pairs leave, some enter), then rebuild.
    std::mt19937_64 rng(1);
    std::normal_distribution<double> g(0.0, 0.3);
    for (Eigen::Index q = 0; q < w.particles.position.cols(); ++q)
        w.particles.position.col(q) = model::wrap(w.cell, w.particles.position.col(q) + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    nbrs(w);
    ASSERT_TRUE(w.neighbours.rebuilt_this_step);
    expect_matches_brute_force(w, nbrs, "after move");

    int kept = 0, fresh = 0;
    for (std::size_t p = 0; p < w.pairs.size(); ++p) {
        const auto c = static_cast<Eigen::Index>(p);
        const std::uint64_t k = key(w.pairs.i[p], w.pairs.j[p]);
        const auto it = std::lower_bound(before.begin(), before.end(), k);
        const bool was_listed = it != before.end() && *it == k;
        const bool was_marked = std::binary_search(marked.begin(), marked.end(), k);
        if (was_marked) {
            const auto old = static_cast<std::size_t>(it - before.begin());
            ++kept;
            EXPECT_EQ(w.pairs.contact[p], 1);
            EXPECT_EQ(w.pairs.sliding[p], old % 2 == 0);
            EXPECT_EQ(w.pairs.xi.col(c), Eigen::Vector3d(w.pairs.i[p], w.pairs.j[p], 0.25));
        } else {
            fresh += !was_listed;
            EXPECT_EQ(w.pairs.contact[p], 0);
            EXPECT_EQ(w.pairs.sliding[p], 0);
            EXPECT_EQ(w.pairs.xi.col(c), Eigen::Vector3d::Zero());
        }
    }
    EXPECT_GT(kept, 100);
    EXPECT_GT(fresh, 100);
}

TEST(Neighbours, RebuildsWhenAParticleMovedMoreThanHalfTheSkin)
{
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt}) {
        World w = random_world(kind, 500, false, 0.3, 21);
        Neighbours nbrs;
        nbrs(w);
        ASSERT_EQ(w.neighbours.rebuilds, 1u);
        const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, -1).normalized();

        // Less than skin / 2: the list stays.
        w.particles.position.col(7) = model::wrap(w.cell, w.particles.position.col(7) + 0.475 * nbrs.skin * dir);
        nbrs(w);
        EXPECT_FALSE(w.neighbours.rebuilt_this_step);
        EXPECT_EQ(w.neighbours.rebuilds, 1u);
        EXPECT_EQ(w.linear.pattern_version, 1u);

        // More than skin / 2 in total since the build: rebuilt.
        w.particles.position.col(7) = model::wrap(w.cell, w.particles.position.col(7) + 0.05 * nbrs.skin * dir);
        nbrs(w);
        EXPECT_TRUE(w.neighbours.rebuilt_this_step);
        EXPECT_EQ(w.neighbours.rebuilds, 2u);
        EXPECT_EQ(w.linear.pattern_version, 2u);

        // A displacement across the periodic boundary counts through the minimum image.
        w.particles.position.col(9) += w.cell.basis.col(1);
        nbrs(w);
        EXPECT_FALSE(w.neighbours.rebuilt_this_step);

        // Forced rebuilds: cutoff cleared, particle count changed, another instance.
        w.neighbours.list_cutoff = 0;
        nbrs(w);
        EXPECT_TRUE(w.neighbours.rebuilt_this_step);
        Neighbours other;
        other(w);
        EXPECT_TRUE(w.neighbours.rebuilt_this_step);
        nbrs(w);
        EXPECT_TRUE(w.neighbours.rebuilt_this_step);
        w.particles.resize(400);
        w.particles.position = w.neighbours.position_at_build.leftCols(400);
        nbrs(w);
        EXPECT_TRUE(w.neighbours.rebuilt_this_step);
        EXPECT_EQ(w.particle_pairs.start.size(), 401u);
    }
}

// The Verlet guarantee in a deforming cell: after every step (cell advanced, particles moved,
// positions wrapped, list maintained) every pair within r_c is in the list.  Particles either
// follow the flow with non-affine noise, or stay at rest in the lab frame while the cell
// deforms, where the lattice shifts alone change the image separations.
TEST(Neighbours, ListHoldsEveryPairWithinTrackingRangeUntilTheNextRebuild)
{
    for (const CellKind kind : {CellKind::lees_edwards, CellKind::kraynik_reinelt, CellKind::mixed})
        for (const bool affine : {true, false}) {
            SCOPED_TRACE(std::string(kind == CellKind::lees_edwards     ? "shear"
                                     : kind == CellKind::kraynik_reinelt ? "extension"
                                                                         : "mixed, beta3 0.5") +
                         (affine ? " affine" : " at rest"));
            World w = random_world(kind, 500, affine, 0.0, 31);
            Neighbours nbrs;
            nbrs.skin = 0.4;   // the rebuild-count bound below is for this skin and noise
            std::mt19937_64 rng(5);
            std::normal_distribution<double> noise(0.0, 0.01);
            const double dt = 0.015;
            const int steps = 150;   // strain 2.25: KR passes one remap, the mixed cell at 0.5 (2.22) one
            for (int s = 0; s < steps; ++s) {
                const double h = std::min(dt, model::strain_to_remap(w.cell, w.flow));
                model::advance_cell(w.cell, w.flow, h);
                auto& x = w.particles.position;
                if (affine)
                    for (Eigen::Index q = 0; q < x.cols(); ++q)
                        x.col(q) += h * (w.flow.grad_u * x.col(q)) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
                if (model::remap_due(w.cell)) model::remap_cell(w.cell);
                for (Eigen::Index q = 0; q < x.cols(); ++q) x.col(q) = model::wrap(w.cell, x.col(q));
                nbrs(w);

                std::vector<std::uint64_t> listed;
                for (std::size_t p = 0; p < w.pairs.size(); ++p) listed.push_back(key(w.pairs.i[p], w.pairs.j[p]));
                for (const auto& e : brute_force(w, 0.0, nbrs.lub_max_gap))
                    ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(), key(e.i, e.j)))
                        << "step " << s << ": pair (" << e.i << ", " << e.j << ") at " << e.image.r.norm()
                        << " missing";
            }
            EXPECT_EQ(w.cell.remaps, kind == CellKind::lees_edwards ? 0 : 1);
            // Following the flow, only the noise and the stretch of the skin trigger rebuilds;
            // at rest in the lab frame the whole affine field is non-affine motion.
            if (affine) {
                EXPECT_LT(w.neighbours.rebuilds, static_cast<std::uint64_t>(steps / 3));
            }
            EXPECT_GE(w.neighbours.rebuilds, 3u);
            RecordProperty(std::string("rebuilds_") + (kind == CellKind::lees_edwards ? "shear" : "extension") +
                               (affine ? "_affine" : "_at_rest"),
                           static_cast<int>(w.neighbours.rebuilds));
        }
}
