// checkpoint_bench.cpp: what checkpoints cost.  The run loop serialises the
// state at every output time (the "last good" copy written when a fault stops the run) and
// writes it to disk every checkpoint_interval; restore() refactorises on resume.  Per N (after
// 20 steps at rate 0.02, so the pair list and the pcg factor are in use): serialise, write
// (tmp + fsync + rename), parse, and restore; counters: checkpoint_MB, bytes/particle,
// step_s (one full step for scale).
#include "bench/bench_support.hpp"
#include "io/checkpoint.hpp"
#include "runtime/world_setup.hpp"
#include "systems/schedule.hpp"
#include "systems/solve.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

namespace {

struct Prepared {
    io::Scene scene;
    components::World world;
    std::unique_ptr<runtime::StepProgram> program;
    double step_seconds = 0;
};

Prepared& prepared(int n)
{
    static std::map<int, std::unique_ptr<Prepared>> cache;
    auto& p = cache[n];
    if (p) return *p;
    p = std::make_unique<Prepared>();
    p->scene.rate = 0.02;
    runtime::setup_world(p->world, p->scene, bench_support::packing(n));
    p->program = systems::make_program(p->scene, p->world);
    p->program->initialise(p->world);
    p->world.integrator.next_stop = 1e300;
    for (int k = 0; k < 19; ++k) p->program->step(p->world);
    const auto t0 = std::chrono::steady_clock::now();
    p->program->step(p->world);
    p->step_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return *p;
}

void counters(benchmark::State& state, const Prepared& p, std::size_t bytes)
{
    state.counters["checkpoint_MB"] = static_cast<double>(bytes) / 1e6;
    state.counters["bytes/particle"] = static_cast<double>(bytes) / static_cast<double>(p.world.particles.size());
    state.counters["step_s"] = p.step_seconds;
}

void serialise(benchmark::State& state)
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto& p = prepared(static_cast<int>(state.range(0)));
    io::LoopState loop;
    std::string bytes;   // reused, as in the run loop
    for (auto _ : state) io::serialize_checkpoint(p.world, loop, "scene", bytes);
    counters(state, p, bytes.size());
}

void write(benchmark::State& state)
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    auto& p = prepared(static_cast<int>(state.range(0)));
    const std::string bytes = io::serialize_checkpoint(p.world, io::LoopState{}, "scene");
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
    const std::string bytes = io::serialize_checkpoint(p.world, io::LoopState{}, "scene");
    components::World world;
    runtime::setup_world(world, p.scene, bench_support::packing(static_cast<int>(state.range(0))));
    auto program = systems::make_program(p.scene, world);
    for (auto _ : state) {
        io::LoopState loop;
        io::parse_checkpoint(bytes, "bench", "scene", world, loop);
        program->restore(world);
    }
    counters(state, p, bytes.size());
}

}  // namespace

BENCHMARK(serialise)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);
BENCHMARK(write)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);
BENCHMARK(parse_and_restore)->Arg(500)->Arg(2000)->Arg(8000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
