// step_bench.cpp: one full predictor-corrector step at phi = 0.54, rate 0.02,
// from a contact-free random start, both flows, 1 and 2 threads.  Counters: steps/s,
// particle_steps/s, strain/s, and seconds per step of every system and solver phase.
// Args: N, flow (0 shear, 1 extension), threads, solver (0 direct, 1 pcg, 2 block-Jacobi,
// 3 incomplete Cholesky: the iterations of the default "auto" before any switch).
#include "bench/bench_support.hpp"
#include "engine/simulation/simulation.hpp"
#include "systems/solve.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

namespace {

// Peak resident memory of the process so far (MB); sizes run in ascending order, so after a
// benchmark it is that size's peak.
double peak_rss_mb()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// OpenBLAS threads for CHOLMOD: SUSPFLOW_BENCH_BLAS_THREADS (default 1, so TBB owns the cores;
// raise it together with OMP_THREAD_LIMIT to compare BLAS threads against TBB threads).
int blas_threads()
{
    const char* v = std::getenv("SUSPFLOW_BENCH_BLAS_THREADS");
    return v ? std::max(1, std::atoi(v)) : 1;
}

model::Solver solver_of(long k)
{
    return k == 0 ? model::Solver::direct
         : k == 1 ? model::Solver::pcg
         : k == 2 ? model::Solver::block_jacobi
                  : model::Solver::incomplete_cholesky;
}

void run_steps(benchmark::State& state, int n, bool shear, model::Solver solver)
{
    state.counters["blas_threads"] = blas_threads();
    io::Scene scene;
    scene.flow = shear ? model::FlowType::shear : model::FlowType::extension;
    scene.rate = 0.02;
    scene.numerics.solver = solver;
    simulation::Simulation sim(scene, bench_support::packing(n), blas_threads());
    components::World& world = sim.world();
    runtime::StepProgram* program = &sim.program();
    bench_support::warm_up(sim);

    const auto before = program->step_timings();
    const auto lin0 = world.linear;
    const double t0 = world.clock.time;
    for (auto _ : state) program->step(world);
    const double steps = static_cast<double>(state.iterations());
    state.counters["steps/s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
    state.counters["particle_steps/s"] = benchmark::Counter(steps * n, benchmark::Counter::kIsRate);
    state.counters["strain/s"] = benchmark::Counter(world.clock.time - t0, benchmark::Counter::kIsRate);
    state.counters["strain_per_step"] = (world.clock.time - t0) / steps;
    const auto after = program->step_timings();
    for (std::size_t k = 0; k < after.size(); ++k)
        state.counters["s/step:" + after[k].first] = (after[k].second - before[k].second) / steps;
    state.counters["s/step:factorise"] = (world.linear.seconds_factorise - lin0.seconds_factorise) / steps;
    state.counters["s/step:triangular"] = (world.linear.seconds_solve - lin0.seconds_solve) / steps;
    state.counters["s/step:assemble"] = (world.linear.seconds_assemble - lin0.seconds_assemble) / steps;
    state.counters["s/step:analyse"] = (world.linear.seconds_analyse - lin0.seconds_analyse) / steps;
    state.counters["s/step:pcg_other"] = (world.linear.seconds_pcg - lin0.seconds_pcg) / steps;
    state.counters["factorisations/step"] = static_cast<double>(world.linear.factorisations - lin0.factorisations) / steps;
    const auto pcg_solves = world.linear.pcg_solves - lin0.pcg_solves;
    state.counters["pcg_iterations/solve"] =
        pcg_solves ? static_cast<double>(world.linear.pcg_iterations - lin0.pcg_iterations) / static_cast<double>(pcg_solves) : 0.0;
    state.counters["pairs"] = static_cast<double>(world.pairs.size());
    state.counters["peak_rss_MB"] = peak_rss_mb();
}

void full_step(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(2)));
    run_steps(state, static_cast<int>(state.range(0)), state.range(1) == 0,
              solver_of(state.range(3)));
}

// Scaling with N: default settings with the pcg, block-Jacobi or incomplete-Cholesky solver,
// shear, one thread, fixed step counts.
void scaling_step(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    run_steps(state, static_cast<int>(state.range(0)), true, solver_of(state.range(1)));
}

}  // namespace

BENCHMARK(full_step)
    ->ArgNames({"N", "ext", "threads", "solver"})
    ->ArgsProduct({{500, 2000, 8000}, {0, 1}, {1, 2}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

BENCHMARK(scaling_step)->ArgNames({"N", "solver"})->ArgsProduct({{500}, {1, 2, 3}})->Iterations(200)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(scaling_step)->ArgNames({"N", "solver"})->ArgsProduct({{2000}, {1, 2, 3}})->Iterations(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(scaling_step)->ArgNames({"N", "solver"})->ArgsProduct({{8000}, {1, 2, 3}})->Iterations(15)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(scaling_step)->ArgNames({"N", "solver"})->ArgsProduct({{32000}, {1, 2, 3}})->Iterations(4)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
