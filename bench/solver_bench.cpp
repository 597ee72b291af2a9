// solver_bench.cpp: the pieces of one solve of the 6N x 6N resistance matrix (issue 5 item 3)
// at phi = 0.54, rate 0.02, after 20 steps from a contact-free start: numeric factorisation,
// a triangular solve of one right-hand side with that factor, and one symmetric mat-vec,
// for each fill-reducing ordering (0 AMD, 1 METIS = "auto", 2 CHOLMOD's own default choice);
// the symbolic analysis time and the factor's nonzeros as counters.  Args: N, ordering.
#include "bench/bench_support.hpp"
#include "engine/world_setup.hpp"
#include "systems/schedule.hpp"
#include "systems/solve.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <map>

namespace {

engine::Ordering ordering_of(long k)
{
    return k == 0 ? engine::Ordering::amd : k == 1 ? engine::Ordering::metis : engine::Ordering::cholmod;
}

// A world 20 steps into a run (pairs, contacts, resistance blocks current).
engine::World stepped_world(int n)
{
    engine::Scene scene;
    scene.rate = 0.02;
    engine::World world;
    engine::setup_world(world, scene, bench_support::packing(n));
    auto program = systems::make_program(scene, world);
    program->initialise(world);
    world.integrator.next_stop = 1e300;
    for (int k = 0; k < 20; ++k) program->step(world);
    return world;
}

void factorise(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    systems::set_blas_threads(1);
    static std::map<int, engine::World> worlds;
    const int n = static_cast<int>(state.range(0));
    if (!worlds.count(n)) worlds.emplace(n, stepped_world(n));
    engine::World world = worlds.at(n);
    systems::SolveOptions options;
    options.ordering = ordering_of(state.range(1));
    options.solver = engine::Solver::direct;
    systems::Solve solve(options);
    solve(world);   // analysis + first factorisation
    const auto lin0 = world.linear;
    for (auto _ : state) solve(world);
    const double calls = static_cast<double>(state.iterations());
    state.counters["factorise_ms"] = 1e3 * (world.linear.seconds_factorise - lin0.seconds_factorise) / calls;
    state.counters["solve3_ms"] = 1e3 * (world.linear.seconds_solve - lin0.seconds_solve) / calls;
    state.counters["assemble_ms"] = 1e3 * (world.linear.seconds_assemble - lin0.seconds_assemble) / calls;
    state.counters["analyse_ms"] = 1e3 * lin0.seconds_analyse;
    const Eigen::VectorXd x = Eigen::VectorXd::Random(world.linear.rhs.rows());
    const auto t0 = std::chrono::steady_clock::now();
    const int products = 20;
    for (int k = 0; k < products; ++k) benchmark::DoNotOptimize(systems::symmetric_multiply(world.linear, x));
    state.counters["matvec_ms"] =
        1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / products;
}

}  // namespace

BENCHMARK(factorise)
    ->ArgNames({"N", "ordering"})
    ->ArgsProduct({{500, 2000}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

BENCHMARK_MAIN();
