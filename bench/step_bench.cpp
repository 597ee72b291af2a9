// step_bench.cpp: one full predictor-corrector step (issue 3 item 10) at phi = 0.54, rate 0.02,
// from a contact-free random start, both flows, 1 and 2 threads.  Counters: steps/s,
// particle_steps/s, strain/s, and seconds per step of every system and solver phase.
// Args: N, flow (0 shear, 1 extension), threads, solver (0 direct, 1 pcg: the scene default).
#include "engine/packing.hpp"
#include "engine/world_setup.hpp"
#include "systems/schedule.hpp"
#include "systems/solve.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <map>
#include <memory>

namespace {

const engine::Configuration& packing(int n)
{
    static std::map<int, engine::Configuration> cache;
    auto it = cache.find(n);
    if (it != cache.end()) return it->second;
    engine::GeneratorSpec g;
    g.n = n;
    g.phi = 0.54;
    g.aspect = n < 1000 ? std::array<double, 3>{5, 5, 2} : std::array<double, 3>{5, 5, 1};
    g.seed = 11;
    return cache.emplace(n, engine::generate_packing(g, 2.9)).first->second;
}

void full_step(benchmark::State& state)
{
    const int n = static_cast<int>(state.range(0));
    const bool shear = state.range(1) == 0;
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(2)));
    systems::set_blas_threads(1);
    engine::Scene scene;
    scene.flow = shear ? engine::FlowType::shear : engine::FlowType::extension;
    scene.rate = 0.02;
    scene.numerics.solver = state.range(3) == 0 ? engine::Solver::direct : engine::Solver::pcg;
    engine::World world;
    engine::setup_world(world, scene, packing(n));
    auto program = systems::make_program(scene, world);
    program->initialise(world);
    world.integrator.next_stop = 1e300;
    for (int k = 0; k < 3; ++k) program->step(world);   // warm up: first analysis, allocations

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
}

}  // namespace

BENCHMARK(full_step)
    ->ArgNames({"N", "ext", "threads", "pcg"})
    ->ArgsProduct({{500, 2000, 8000}, {0, 1}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

BENCHMARK_MAIN();
