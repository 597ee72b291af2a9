// brownian_bench.cpp: what the thermal forces cost (physics.md 16).  One predictor-corrector step
// at phi = 0.54 from a contact-free random start, shear at Pe = 10 (F_R(0) = 10 kT / a), explicit
// springs, a fixed step of 1e-4, one thread, with and without the thermal force: the same scene
// otherwise.  Counters: steps/s, particle_steps/s and seconds per step of every system.
// Args: N, brownian (0 or 1), direct (1: the direct solver; 0: the default "auto").
#include "bench/bench_support.hpp"
#include "engine/simulation/simulation.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>

namespace {

void brownian_step(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    const int n = static_cast<int>(state.range(0));
    io::Scene scene;
    scene.flow = model::FlowType::shear;
    scene.numerics.contact_integrator = model::ContactIntegrator::explicit_springs;
    scene.numerics.fixed_dt = 1e-4;
    scene.physics.kn = 1e4;
    scene.physics.kt = 5e3;
    scene.numerics.solver = state.range(2) ? model::Solver::direct : model::Solver::automatic;
    if (state.range(1)) {
        scene.physics.brownian = true;
        scene.physics.repulsion_strength = 10;
        scene.rate = 10;   // Pe
    } else {
        scene.rate = 1;   // F_R(0) / F_H = 1, as 10 kT / a at Pe = 10
    }
    simulation::Simulation sim(scene, bench_support::packing(n), 1);
    components::World& world = sim.world();
    runtime::StepProgram* program = &sim.program();
    bench_support::warm_up(sim);
    const auto before = program->step_timings();
    for (auto _ : state) program->step(world);
    const double steps = static_cast<double>(state.iterations());
    state.counters["steps/s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
    state.counters["particle_steps/s"] = benchmark::Counter(steps * n, benchmark::Counter::kIsRate);
    const auto after = program->step_timings();
    for (std::size_t k = 0; k < after.size(); ++k) {
        const auto was = std::find_if(before.begin(), before.end(), [&](const auto& b) { return b.first == after[k].first; });
        state.counters["s/step:" + after[k].first] = (after[k].second - (was != before.end() ? was->second : 0.0)) / steps;
    }
    state.counters["pairs"] = static_cast<double>(world.pairs.size());
}

}  // namespace

BENCHMARK(brownian_step)
    ->ArgNames({"N", "brownian", "direct"})
    ->ArgsProduct({{500, 2000}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

BENCHMARK_MAIN();
