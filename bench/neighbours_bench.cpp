// neighbours_bench.cpp: cost of the neighbour-list rebuild and of one geometry update of the
// listed pairs (minimum image, distance, normal, gap) at phi = 0.55, growing N at fixed density.
// Arguments: N, threads, flow (0 shear, 1 extension); names carry "/N/" for the smoke filter.
#include "systems/neighbours.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/model/flow_setup.hpp"

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <random>

namespace {

using components::CellKind;

// N monodisperse spheres at uniform random positions in a 5:5:2 cell at a moderate strain
// (shear: strain 0.7; extension: eps = 0.6 of the 0.96 period).
components::World make_world(std::size_t n, CellKind kind)
{
    components::World w;
    const double l = std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * M_PI / 0.55 / 0.4);
    w.cell = model::make_cell(kind, l, l, 0.4 * l);
    w.flow = kind == CellKind::lees_edwards ? model::make_shear_flow() : model::make_extension_flow();
    model::advance_cell(w.cell, w.flow, kind == CellKind::lees_edwards ? 0.7 : 1.2);
    w.particles.resize(n);
    std::mt19937_64 rng(n);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t q = 0; q < n; ++q)
        w.particles.position.col(static_cast<Eigen::Index>(q)) =
            model::wrap(w.cell, w.cell.basis * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    return w;
}

CellKind kind_of(const benchmark::State& state)
{
    return state.range(2) == 0 ? CellKind::lees_edwards : CellKind::kraynik_reinelt;
}

void set_rates(benchmark::State& state, const components::World& w)
{
    state.counters["pairs"] = static_cast<double>(w.pairs.size());
    state.counters["pairs/s"] =
        benchmark::Counter(static_cast<double>(w.pairs.size()), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["particles/s"] =
        benchmark::Counter(static_cast<double>(w.particles.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_NeighbourRebuild(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(1)));
    components::World w = make_world(static_cast<std::size_t>(state.range(0)), kind_of(state));
    systems::Neighbours nbrs;
    nbrs.rebuild(w);
    for (auto _ : state) {
        nbrs.rebuild(w);
        benchmark::DoNotOptimize(w.pairs.i.data());
        benchmark::ClobberMemory();
    }
    set_rates(state, w);
}

// The per-step geometry update of the listed pairs, as the pair-update system does it.
void BM_PairGeometryUpdate(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(1)));
    components::World w = make_world(static_cast<std::size_t>(state.range(0)), kind_of(state));
    systems::Neighbours nbrs;
    nbrs.rebuild(w);
    auto& pairs = w.pairs;
    const auto& x = w.particles.position;
    const auto& a = w.particles.radius;
    for (auto _ : state) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 1024), [&](const auto& range) {
            for (std::size_t p = range.begin(); p != range.end(); ++p) {
                const auto c = static_cast<Eigen::Index>(p);
                const auto i = pairs.i[p], j = pairs.j[p];
                const auto image = model::minimum_image(w.cell, x.col(j) - x.col(i));
                const double distance = image.r.norm();
                pairs.r.col(c) = image.r;
                pairs.shift.col(c) = image.shift;
                pairs.normal.col(c) = image.r / distance;
                pairs.distance[p] = distance;
                pairs.gap[p] = distance / (0.5 * (a[i] + a[j])) - 2.0;
            }
        });
        benchmark::ClobberMemory();
    }
    set_rates(state, w);
}

void arguments(benchmark::internal::Benchmark* b)
{
    b->ArgsProduct({{500, 2000, 8000, 32000}, {1, 2}, {0, 1}})->UseRealTime()->Unit(benchmark::kMicrosecond);
}

}  // namespace

BENCHMARK(BM_NeighbourRebuild)->Apply(arguments);
BENCHMARK(BM_PairGeometryUpdate)->Apply(arguments);

BENCHMARK_MAIN();
