// simulation.hpp: the front door: one simulation of a scene, built in one sequence for the
// apps, the Python module and the benchmarks.  It holds the thread limit of the scene (TBB owns
// the cores; CHOLMOD's BLAS is held at one thread), the World at t = 0 from the scene's
// configuration, a given one, or a run folder's checkpoint, and the step program; `run` runs the
// scene into its folder (design.md 1).
#pragma once

#include "engine/io/configuration.hpp"
#include "engine/io/scene.hpp"
#include "engine/runtime/program.hpp"
#include "engine/simulation/run.hpp"
#include "components/world.hpp"

#include <tbb/global_control.h>

#include <iosfwd>
#include <memory>

namespace simulation {

// Where the particles of a new Simulation come from.
enum class Start {
    scene,        // the scene's configuration file or generator
    checkpoint,   // the checkpoint in the scene's run folder, when it has one (else as scene)
};

// The configuration a Simulation of `scene` starts from under `start`.
io::Configuration starting_configuration(const io::Scene& scene, Start start);

// The worker count a scene runs with: numerics.threads, or every core for 0.
int thread_count(const io::Scene& scene);

class Simulation {
public:
    explicit Simulation(io::Scene scene, Start start = Start::scene);
    // `blas_threads`: CHOLMOD's BLAS threads, 1 but where a benchmark compares them with TBB's.
    Simulation(io::Scene scene, const io::Configuration& configuration, int blas_threads = 1);
    ~Simulation();
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    // The scene may change where the run loop reads it (its strain) before run().
    io::Scene& scene() { return scene_; }
    const io::Scene& scene() const { return scene_; }
    components::World& world() { return world_; }
    runtime::StepProgram& program() { return *program_; }
    int threads() const { return threads_; }

    // Prepares the run folder (created, or kept for a resume, with the configuration copied in)
    // and runs the scene's strain from the world's state (simulation::run).
    RunResult run(std::ostream& log, const RunOptions& options = {});

private:
    io::Scene scene_;
    int threads_ = 1;
    std::unique_ptr<tbb::global_control> parallelism_;
    components::World world_;
    std::unique_ptr<runtime::StepProgram> program_;

    void build(const io::Configuration& configuration, int blas_threads);
};

}  // namespace simulation
