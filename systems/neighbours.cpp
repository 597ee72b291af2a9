#include "systems/neighbours.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/model/error.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

// Why the rebuild test is correct in a deforming cell.  The naive test "some particle moved
// more than skin/2" is not enough here: a lattice vector B m changes in time by (F - I) B m,
// so the separation from i to a distant image of j changes even when neither particle moves
// in the lab frame.  Instead let F be the affine map of the imposed flow since the build
// (x -> F x, lattice origin fixed); it carries the build lattice onto the current one.  Write
// x_i(t) = F x_i(b) + delta_i modulo the current lattice (delta_i: non-affine displacement).
// Every image separation of (i, j) at t is then F (an image separation at b) + delta_j -
// delta_i, so an unlisted pair (all images >= r_c + skin at b) is still beyond r_c while
//     2 max|delta| <= sigma_min(F) (r_c + skin) - r_c     (largest r_c, the worst case),
// sigma_min the smallest singular value of F.  With F = I this is max|delta| <= skin/2.
// Listed pairs need no test: the geometry system re-takes their minimum image every step.

namespace systems {

using components::Cell;
using components::CellKind;

runtime::Access Neighbours::access()
{
    using runtime::Field;
    return {{Field::position, Field::radius, Field::cell},
            {Field::pair_list, Field::pair_geometry, Field::pair_state, Field::linear_system,  // pattern_version
             Field::neighbour_state}};
}

namespace {

using Scratch = NeighbourScratch;

constexpr std::size_t particles_per_task = 256;   // search tasks: fixed bin ranges of about this many

// The cell's lattice in a reduced basis: in-plane vectors Lagrange-Gauss reduced (nearly
// orthogonal whatever the strain), L3 unchanged.  Binning in it keeps bins as fat as the
// lattice allows, also in a Kraynik-Reinelt cell just before its remap.
struct ReducedLattice {
    Eigen::Matrix3d basis, inverse;
    Eigen::Vector3d height;   // distance between opposite faces, per fractional axis
};

ReducedLattice reduce(const Cell& cell)
{
    const Eigen::Matrix3d reduced = model::gauss_reduced_basis(cell.basis);
    const Eigen::Vector3d u = reduced.col(0), v = reduced.col(1), w = reduced.col(2);
    ReducedLattice lattice;
    lattice.basis = reduced;
    lattice.inverse = lattice.basis.inverse();
    const double volume = std::abs(lattice.basis.determinant());
    lattice.height = Eigen::Vector3d(volume / v.cross(w).norm(), volume / w.cross(u).norm(),
                                     volume / u.cross(v).norm());
    return lattice;
}

// Largest list cutoff for which every pair in range has one image in range, the minimum
// image of model::minimum_image is exact, and rounding reduced fractional differences finds
// that image (the prefilter below): half the smallest reduced height (which is below half
// the shortest lattice vector); Lees-Edwards' rounding along y then x also needs Lx, Ly.
double cutoff_limit(const Cell& cell, const ReducedLattice& lattice)
{
    double limit = lattice.height.minCoeff();
    if (cell.kind == CellKind::lees_edwards) limit = std::min({limit, cell.lx, cell.ly});
    return 0.5 * limit;
}

// The affine map F since the build (see the top of the file), chosen among the maps that
// carry the build lattice onto the current one; nullopt when the cells are not related.
std::optional<Eigen::Matrix3d> affine_map_since(const Cell& build, const Cell& now)
{
    if (build.kind != now.kind || build.lx != now.lx || build.ly != now.ly || build.lz != now.lz ||
        build.beta3 != now.beta3)
        return std::nullopt;
    Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
    if (now.kind == CellKind::lees_edwards) {
        // The shift is known modulo Lx; the shortest representative is the physical strain
        // for any realistic interval between builds (a longer one only costs a rebuild).
        double d = now.shift - build.shift;
        d -= now.lx * std::round(d / now.lx);
        f(0, 1) = d / now.ly;
    } else {
        f = model::stretch_between(build, now);
    }
    return f;
}

double list_cutoff_for(const components::Particles& particles, double skin, double h_max)
{
    if (particles.size() == 0) return skin;
    const double a_max = particles.radius.maxCoeff();
    // model::tracking_range(ai, aj) <= model::tracking_range(a_max, a_max) in both branches.
    return model::tracking_range(a_max, a_max, h_max) + skin;
}

std::uint64_t pair_key(std::int32_t i, std::int32_t j)
{
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
           static_cast<std::uint32_t>(j);
}

// Keep what the carry-over needs from the old list, sorted by key (ours is sorted already).
void save_history(const components::Pairs& old_pairs, Scratch& sc)
{
    const std::size_t m = old_pairs.size();
    sc.old_key.clear();
    const bool complete = old_pairs.j.size() == m && old_pairs.contact.size() == m &&
                          old_pairs.sliding.size() == m && static_cast<std::size_t>(old_pairs.xi.cols()) == m;
    if (!complete) return;
    sc.old_key.resize(m);
    sc.old_contact.resize(m);
    sc.old_sliding.resize(m);
    sc.old_xi.resize(m);
    for (std::size_t k = 0; k < m; ++k) sc.old_key[k] = pair_key(old_pairs.i[k], old_pairs.j[k]);
    if (std::is_sorted(sc.old_key.begin(), sc.old_key.end())) {
        std::copy(old_pairs.contact.begin(), old_pairs.contact.end(), sc.old_contact.begin());
        std::copy(old_pairs.sliding.begin(), old_pairs.sliding.end(), sc.old_sliding.begin());
        for (std::size_t k = 0; k < m; ++k) sc.old_xi[k] = old_pairs.xi.col(static_cast<Eigen::Index>(k));
        return;
    }
    std::vector<std::size_t> order(m);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return sc.old_key[x] < sc.old_key[y]; });
    std::vector<std::uint64_t> keys(m);
    for (std::size_t k = 0; k < m; ++k) {
        const std::size_t o = order[k];
        keys[k] = sc.old_key[o];
        sc.old_contact[k] = old_pairs.contact[o];
        sc.old_sliding[k] = old_pairs.sliding[o];
        sc.old_xi[k] = old_pairs.xi.col(static_cast<Eigen::Index>(o));
    }
    sc.old_key.swap(keys);
}

// Contact history onto the same keys (i, j) of the new list: one merge of two sorted lists.
void carry_history(const Scratch& sc, components::Pairs& pairs)
{
    const std::size_t m_old = sc.old_key.size();
    std::size_t k = 0;
    for (std::size_t p = 0; p < pairs.size() && k < m_old; ++p) {
        const std::uint64_t key = pair_key(pairs.i[p], pairs.j[p]);
        while (k < m_old && sc.old_key[k] < key) ++k;
        if (k < m_old && sc.old_key[k] == key) {
            pairs.contact[p] = sc.old_contact[k];
            pairs.sliding[p] = sc.old_sliding[k];
            pairs.xi.col(static_cast<Eigen::Index>(p)) = sc.old_xi[k];
        }
    }
}

// For each particle its pairs in ascending pair index.  With pairs sorted by (i, j) the pairs
// where q is j (from smaller i) all precede those where q is i.
void build_particle_pairs(std::size_t n, const components::Pairs& pairs, Scratch& sc,
                          components::ParticlePairs& out)
{
    const std::size_t m = pairs.size();
    const auto& first = sc.first;
    sc.count_as_j.assign(n, 0);
    for (std::size_t p = 0; p < m; ++p) ++sc.count_as_j[static_cast<std::size_t>(pairs.j[p])];
    out.start.assign(n + 1, 0);
    for (std::size_t q = 0; q < n; ++q)
        out.start[q + 1] = out.start[q] + sc.count_as_j[q] + static_cast<std::int32_t>(first[q + 1] - first[q]);
    out.pair.resize(2 * m);
    out.second.assign(2 * m, 0);

    // Second members in pair order (serial, one pass) ...
    sc.cursor.assign(out.start.begin(), out.start.end() - 1);
    for (std::size_t p = 0; p < m; ++p) {
        const auto slot = static_cast<std::size_t>(sc.cursor[static_cast<std::size_t>(pairs.j[p])]++);
        out.pair[slot] = static_cast<std::int32_t>(p);
        out.second[slot] = 1;
    }

    // ... then first members, a contiguous block per particle.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const auto& range) {
        for (std::size_t q = range.begin(); q != range.end(); ++q) {
            auto slot = static_cast<std::size_t>(out.start[q] + sc.count_as_j[q]);
            for (std::size_t p = first[q]; p != first[q + 1]; ++p, ++slot)
                out.pair[slot] = static_cast<std::int32_t>(p);
        }
    });
}

}  // namespace

void Neighbours::operator()(components::World& world)
{
    if (needs_rebuild(world))
        rebuild(world);
    else
        world.neighbours.rebuilt_this_step = false;
}

void Neighbours::adopt(components::World& world)
{
    last_build.world = &world;
    last_build.rebuilds = world.neighbours.rebuilds;
    last_build.cell = world.neighbours.cell_at_build;
}

bool Neighbours::needs_rebuild(const components::World& world) const
{
    const auto& book = world.neighbours;
    const auto& particles = world.particles;
    const std::size_t n = particles.size();

    // Never built by us for this world, or built for other sizes, radii or parameters.
    if (book.list_cutoff == 0 || world.pairs.size() == 0) return true;
    if (last_build.world != &world || last_build.rebuilds != book.rebuilds) return true;
    if (static_cast<std::size_t>(book.position_at_build.cols()) != n ||
        static_cast<std::size_t>(particles.position.cols()) != n ||
        world.particle_pairs.start.size() != n + 1)
        return true;
    if (book.list_cutoff != list_cutoff_for(particles, skin, lub_max_gap)) return true;

    // Allowed non-affine displacement: the skin shrunk by the affine stretch since the build.
    const auto f = affine_map_since(last_build.cell, world.cell);
    if (!f) return true;
    const double sigma_min = Eigen::JacobiSVD<Eigen::Matrix3d>(*f).singularValues().minCoeff();
    const double r_c_max = book.list_cutoff - skin;
    const double allowed = 0.5 * (sigma_min * book.list_cutoff - r_c_max);
    if (!(allowed > 0)) return true;

    // Largest non-affine displacement, through the minimum image (positions are wrapped).
    const Eigen::Matrix3d map = *f;
    const double max_sq = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 2048), 0.0,
        [&](const auto& range, double acc) {
            for (std::size_t q = range.begin(); q != range.end(); ++q) {
                const auto c = static_cast<Eigen::Index>(q);
                const Eigen::Vector3d d = particles.position.col(c) - map * book.position_at_build.col(c);
                acc = std::max(acc, model::minimum_image(world.cell, d).r.squaredNorm());
            }
            return acc;
        },
        [](double a, double b) { return std::max(a, b); });
    return !(max_sq <= allowed * allowed);
}

void Neighbours::rebuild(components::World& world)
{
    const auto& particles = world.particles;
    const auto& position = particles.position;
    const auto& radius = particles.radius;
    const Cell& cell = world.cell;
    const std::size_t n = particles.size();
    const double h_max = lub_max_gap;
    const double cutoff = list_cutoff_for(particles, skin, h_max);

    // Checks: finite positions, a cutoff the cell can hold.
    if (static_cast<std::size_t>(position.cols()) != n)
        throw model::Error("neighbours: " + std::to_string(position.cols()) + " positions for " +
                            std::to_string(n) + " radii");
    for (std::size_t q = 0; q < n; ++q)
        if (!position.col(static_cast<Eigen::Index>(q)).allFinite())
            throw model::Error("neighbours: particle " + std::to_string(q) +
                                " has a non-finite position");
    const ReducedLattice lattice = reduce(cell);
    const double limit = cutoff_limit(cell, lattice);
    if (n > 0 && !(cutoff < limit))
        throw model::Error("neighbours: r_c + skin = " + std::to_string(cutoff) +
                            " of the largest pair is not below half the smallest cell height " +
                            std::to_string(limit) + " (a); enlarge the cell or reduce the skin");

    // Bins along the reduced axes, each at least one cutoff thick, so a pair in range sits in
    // neighbouring bins (periodically); capped near 2N bins for dilute systems.
    std::array<int, 3> bins{};
    for (int k = 0; k < 3; ++k)
        bins[k] = std::max(1, static_cast<int>(std::floor(lattice.height[k] / (cutoff * (1 + 1e-12)))));
    const double bin_cap = std::max(27.0, 2.0 * static_cast<double>(n));
    while (double(bins[0]) * bins[1] * bins[2] > bin_cap) {
        int& largest = *std::max_element(bins.begin(), bins.end());
        largest = std::max(1, largest / 2);
    }
    const std::size_t bin_count = static_cast<std::size_t>(bins[0]) * bins[1] * bins[2];

    // Reduced fractional coordinates, wrapped to [0, 1), and the bin of each particle.
    Scratch& sc = scratch;
    std::vector<Eigen::Vector3d> frac(n);
    sc.bin_of.resize(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048), [&](const auto& range) {
        for (std::size_t q = range.begin(); q != range.end(); ++q) {
            Eigen::Vector3d g = lattice.inverse * position.col(static_cast<Eigen::Index>(q));
            std::array<int, 3> b{};
            for (int k = 0; k < 3; ++k) {
                g[k] -= std::floor(g[k]);
                if (g[k] >= 1.0) g[k] -= 1.0;
                b[k] = std::min(bins[k] - 1, static_cast<int>(g[k] * bins[k]));
            }
            frac[q] = g;
            sc.bin_of[q] = static_cast<std::uint32_t>((b[0] * bins[1] + b[1]) * bins[2] + b[2]);
        }
    });

    // Counting sort into bins (ascending index within a bin), with the data the search reads
    // copied in bin order so that a stencil touches contiguous memory.
    sc.bin_start.assign(bin_count + 1, 0);
    for (std::size_t q = 0; q < n; ++q) ++sc.bin_start[sc.bin_of[q] + 1];
    std::partial_sum(sc.bin_start.begin(), sc.bin_start.end(), sc.bin_start.begin());
    sc.member.resize(n);
    sc.member_frac.resize(n);
    sc.member_pos.resize(n);
    sc.member_radius.resize(n);
    sc.cursor.assign(sc.bin_start.begin(), sc.bin_start.end() - 1);
    for (std::size_t q = 0; q < n; ++q) {
        const auto slot = static_cast<std::size_t>(sc.cursor[sc.bin_of[q]]++);
        sc.member[slot] = static_cast<std::uint32_t>(q);
        sc.member_frac[slot] = frac[q];
        sc.member_pos[slot] = position.col(static_cast<Eigen::Index>(q));
        sc.member_radius[slot] = radius[static_cast<Eigen::Index>(q)];
    }

    // Stencil offsets per axis, without repeats when an axis has one or two bins.
    std::array<std::vector<int>, 3> offsets;
    for (int k = 0; k < 3; ++k)
        offsets[k] = bins[k] == 1 ? std::vector<int>{0}
                   : bins[k] == 2 ? std::vector<int>{0, 1}
                                  : std::vector<int>{-1, 0, 1};

    // Search, bin range by bin range (fixed ranges; spatial order keeps the stencil in cache):
    // every particle i collects its partners j > i, sorted by j.  A cheap prefilter (folded
    // reduced fractional difference, exact below cutoff_limit) spares most minimum images;
    // the kept geometry is model::minimum_image's, as in the pair-update system.
    const std::size_t bins_per_task = std::max<std::size_t>(
        1, bin_count * particles_per_task / std::max<std::size_t>(n, 1));
    const std::size_t tasks = (bin_count + bins_per_task - 1) / bins_per_task;
    sc.found.resize(tasks);
    sc.source_chunk.resize(n);
    sc.source_begin.resize(n);
    sc.first.assign(n + 1, 0);
    const double prefilter_sq = std::pow(cutoff * (1 + 1e-8), 2);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tasks, 1), [&](const auto& range) {
        for (std::size_t t = range.begin(); t != range.end(); ++t) {
            auto& out = sc.found[t];
            out.clear();
            const std::size_t bin_end = std::min(bin_count, (t + 1) * bins_per_task);
            for (std::size_t b = t * bins_per_task; b != bin_end; ++b) {
                const int b2 = static_cast<int>(b % bins[2]);
                const int b1 = static_cast<int>((b / bins[2]) % bins[1]);
                const int b0 = static_cast<int>(b / (static_cast<std::size_t>(bins[2]) * bins[1]));
                for (std::uint32_t si = sc.bin_start[b]; si != sc.bin_start[b + 1]; ++si) {
                    const std::uint32_t i = sc.member[si];
                    const Eigen::Vector3d gi = sc.member_frac[si], xi = sc.member_pos[si];
                    const double ai = sc.member_radius[si];
                    const std::size_t begin = out.size();
                    for (int o0 : offsets[0])
                        for (int o1 : offsets[1])
                            for (int o2 : offsets[2]) {
                                const int n0 = (b0 + o0 + bins[0]) % bins[0];
                                const int n1 = (b1 + o1 + bins[1]) % bins[1];
                                const int n2 = (b2 + o2 + bins[2]) % bins[2];
                                const auto nb = static_cast<std::size_t>((n0 * bins[1] + n1) * bins[2] + n2);
                                for (std::uint32_t s = sc.bin_start[nb]; s != sc.bin_start[nb + 1]; ++s) {
                                    if (sc.member[s] <= i) continue;
                                    // Both in [0, 1): fold the difference into [-1/2, 1/2].
                                    Eigen::Vector3d dg = sc.member_frac[s] - gi;
                                    for (int k = 0; k < 3; ++k)
                                        dg[k] += dg[k] > 0.5 ? -1.0 : dg[k] < -0.5 ? 1.0 : 0.0;
                                    if ((lattice.basis * dg).squaredNorm() >= prefilter_sq) continue;
                                    const auto image = model::minimum_image(cell, sc.member_pos[s] - xi);
                                    if (image.r.norm() < model::tracking_range(ai, sc.member_radius[s], h_max) + skin)
                                        out.push_back({static_cast<std::int32_t>(sc.member[s]), image.r});
                                }
                            }
                    std::sort(out.begin() + static_cast<std::ptrdiff_t>(begin), out.end(),
                              [](const Scratch::Candidate& x, const Scratch::Candidate& y) { return x.j < y.j; });
                    sc.source_chunk[i] = static_cast<std::uint32_t>(t);
                    sc.source_begin[i] = static_cast<std::uint32_t>(begin);
                    sc.first[i + 1] = out.size() - begin;
                }
            }
        }
    });
    std::partial_sum(sc.first.begin(), sc.first.end(), sc.first.begin());   // first pair of each i
    const std::size_t m = sc.first[n];

    // The new list in (i, j) order with the build geometry (shift = r - d bit for bit as in
    // model::minimum_image); history carried by key.
    save_history(world.pairs, sc);
    auto& pairs = world.pairs;
    pairs.resize(m);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const auto& range) {
        for (std::size_t q = range.begin(); q != range.end(); ++q) {
            const auto iq = static_cast<Eigen::Index>(q);
            const Scratch::Candidate* cand = sc.found[sc.source_chunk[q]].data() + sc.source_begin[q];
            for (std::size_t p = sc.first[q]; p != sc.first[q + 1]; ++p, ++cand) {
                const auto col = static_cast<Eigen::Index>(p);
                const double ai = radius[iq], aj = radius[cand->j];
                const double distance = cand->r.norm();
                pairs.i[p] = static_cast<std::int32_t>(q);
                pairs.j[p] = cand->j;
                pairs.r.col(col) = cand->r;
                pairs.shift.col(col) = cand->r - (position.col(cand->j) - position.col(iq));
                // Coincident centres have no direction; leave the normal zero.
                if (distance > 0) pairs.normal.col(col) = cand->r / distance;
                pairs.distance[p] = distance;
                pairs.gap[p] = distance / (0.5 * (ai + aj)) - 2.0;
                pairs.tracked[p] = distance < model::tracking_range(ai, aj, h_max) ? 1 : 0;
            }
        }
    });
    carry_history(sc, pairs);
    build_particle_pairs(n, pairs, sc, world.particle_pairs);

    // Bookkeeping for the rebuild test and for the solver's symbolic analysis.
    auto& book = world.neighbours;
    book.position_at_build = position;
    book.list_cutoff = cutoff;
    book.rebuilds += 1;
    book.rebuilt_this_step = true;
    book.cell_at_build = cell;
    world.linear.pattern_version += 1;
    last_build.world = &world;
    last_build.rebuilds = book.rebuilds;
    last_build.cell = cell;
}

}  // namespace systems
