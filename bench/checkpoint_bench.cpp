// checkpoint_bench.cpp: what checkpoints cost.  The run loop serialises the
// state at every output time (the "last good" copy written when a fault stops the run) and
// writes it to disk every checkpoint_interval; restore() refactorises on resume.  Per N (after
// 20 steps at rate 0.02, so the pair list and the pcg factor are in use): serialise, write
// (tmp + fsync + rename), parse, and restore; counters: checkpoint_MB, bytes/particle,
// step_s (one full step for scale).
#include "bench/bench_support.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/simulation/simulation.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

namespace {

struct Prepared {
    std::unique_ptr<simulation::Simulation> sim;
    double step_seconds = 0;
    const io::Scene& scene() const { return sim->scene(); }
    components::World& world() const { return sim->world(); }
};

Prepared& prepared(int n)
{
    static std::map<int, std::unique_ptr<Prepared>> cache;
    auto& p = cache[n];
    if (p) return *p;
    p = std::make_unique<Prepared>();
    io::Scene scene;
    scene.rate = 0.02;
    p->sim = std::make_unique<simulation::Simulation>(scene, bench_support::packing(n));
    components::World& world = p->world();
    runtime::StepProgram& program = p->sim->program();
    program.initialise(world);
    world.integrator.next_stop = 1e300;
    for (int k = 0; k < 19; ++k) program.step(world);
    const auto t0 = std::chrono::steady_clock::now();
    program.step(world);
    p->step_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return *p;
}

void counters(benchmark::State& state, const Prepared& p, std::size_t bytes)
{
    state.counters["checkpoint_MB"] = static_cast<double>(bytes) / 1e6;
    state.counters["bytes/particle"] = static_cast<double>(bytes) / static_cast<double>(p.world().particles.size());
    state.counters["step_s"] = p.step_seconds;
}

void serialise(benchmark::State& state)
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto& p = prepared(static_cast<int>(state.range(0)));
    io::LoopState loop;
    std::string bytes;   // reused, as in the run loop
    for (auto _ : state) io::serialize_checkpoint(p.world(), loop, "scene", bytes);
    counters(state, p, bytes.size());
}

void write(benchmark::State& state)
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto& p = prepared(static_cast<int>(state.range(0)));
    const std::string bytes = io::serialize_checkpoint(p.world(), io::LoopState{}, "scene");
    const auto dir = std::filesystem::temp_directory_path() / "suspflow_checkpoint_bench";
    std::filesystem::create_directories(dir);
    for (auto _ : state) io::write_checkpoint(dir.string(), bytes);
    std::filesystem::remove_all(dir);
    counters(state, p, bytes.size());
}

void parse_and_restore(benchmark::State& state)
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto& p = prepared(static_cast<int>(state.range(0)));
    const std::string bytes = io::serialize_checkpoint(p.world(), io::LoopState{}, "scene");
    simulation::Simulation target(p.scene(), bench_support::packing(static_cast<int>(state.range(0))));
    for (auto _ : state) {
        io::LoopState loop;
        io::parse_checkpoint(bytes, "bench", "scene", target.world(), loop);
        target.program().restore(target.world());
    }
    counters(state, p, bytes.size());
}

}  // namespace

BENCHMARK(serialise)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);
BENCHMARK(write)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);
BENCHMARK(parse_and_restore)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
