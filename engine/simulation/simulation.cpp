#include "engine/simulation/simulation.hpp"

#include "engine/io/checkpoint.hpp"
#include "engine/io/run_configuration.hpp"
#include "engine/io/run_output.hpp"
#include "engine/simulation/program.hpp"
#include "engine/simulation/world_setup.hpp"
#include "systems/solve.hpp"

#include <tbb/info.h>

#include <filesystem>

namespace simulation {

int thread_count(const io::Scene& scene)
{
    return scene.numerics.threads > 0 ? scene.numerics.threads : tbb::info::default_concurrency();
}

io::Configuration starting_configuration(const io::Scene& scene, Start start)
{
    // A resumed run takes its particles from the checkpoint: no packing to regenerate.
    const bool resume = start == Start::checkpoint && io::has_checkpoint(scene.output.dir);
    return resume ? io::checkpoint_configuration(scene.output.dir) : scene_configuration(scene);
}

Simulation::Simulation(io::Scene scene, Start start) : scene_(std::move(scene))
{
    build(starting_configuration(scene_, start), 1);
}

Simulation::Simulation(io::Scene scene, const io::Configuration& configuration, int blas_threads)
    : scene_(std::move(scene))
{
    build(configuration, blas_threads);
}

Simulation::~Simulation() = default;

void Simulation::build(const io::Configuration& configuration, int blas_threads)
{
    threads_ = thread_count(scene_);
    parallelism_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                         static_cast<std::size_t>(threads_));
    systems::set_blas_threads(blas_threads);   // 1: TBB owns the cores
    setup_world(world_, scene_, configuration);
    program_ = make_program(scene_, world_);
}

RunResult Simulation::run(std::ostream& log, const RunOptions& options)
{
    io::prepare_run_folder(scene_.output.dir, scene_.output.overwrite || options.resume);
    if (options.resume && !options.resume_key.empty()) {   // an extension: complete no longer
        std::error_code ec;
        std::filesystem::remove(scene_.output.dir + "/summary.json", ec);
    }
    io::keep_configuration_in_run_folder(scene_, scene_.output.dir, options.resume);
    return simulation::run(scene_, world_, *program_, log, options);
}

}  // namespace simulation
