#include "apps/run_app.hpp"

#include "engine/io/checkpoint.hpp"
#include "engine/io/configuration.hpp"
#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"
#include "engine/runtime/interrupt.hpp"
#include "engine/simulation/extension.hpp"
#include "engine/simulation/run.hpp"
#include "engine/io/run_configuration.hpp"
#include "engine/io/run_lock.hpp"
#include "engine/io/run_output.hpp"
#include "engine/io/scene_parser.hpp"
#include "engine/io/scene_schema.hpp"
#include "engine/simulation/simulation.hpp"
#include "engine/simulation/world_setup.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace apps {

namespace {

std::string toml_string(const std::string& s)
{
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

template <class T>
std::string number(T v)
{
    if constexpr (std::is_floating_point_v<T>) {
        return model::shortest_text(v);
    } else {
        return std::to_string(v);
    }
}

// CHOLMOD's OpenMP loops ask for 4 threads and OpenBLAS may start its own: on top of TBB they
// oversubscribe the cores. Both read their limits when the libraries load, before main, so set
// them and restart the program once (OMP_THREAD_LIMIT=1, OPENBLAS_NUM_THREADS=1) unless the
// user has chosen values.
void restart_with_one_thread_libraries(char** argv)
{
    if (std::getenv("OMP_THREAD_LIMIT") && std::getenv("OPENBLAS_NUM_THREADS")) return;
    if (!std::getenv("OMP_THREAD_LIMIT")) setenv("OMP_THREAD_LIMIT", "1", 1);
    if (!std::getenv("OPENBLAS_NUM_THREADS")) setenv("OPENBLAS_NUM_THREADS", "1", 1);
    execv("/proc/self/exe", argv);   // returns only on failure: then run as we are
}

const char* flow_word(model::FlowType flow)
{
    return flow == model::FlowType::shear ? "shear" : flow == model::FlowType::extension ? "extension" : "mixed";
}

// A scene file that names another flow is refused rather than silently run as this one.
// An error bar to two significant figures, trailing zeros kept: 1.0, 0.38, 0.050, 65, 120.
std::string two_significant(double x)
{
    if (!std::isfinite(x) || x == 0) return x == 0 ? "0" : "n/a";
    const int exponent = static_cast<int>(std::floor(std::log10(std::abs(x))));
    const double step = std::pow(10.0, exponent - 1);
    const double rounded = std::round(x / step) * step;   // may carry to the next decade (9.96 -> 10)
    const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(std::abs(rounded)))));
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", digits, rounded);
    return text;
}

void refuse_another_flow(const std::string& scene_file, const std::vector<std::string>& sets, model::FlowType flow)
{
    io::Scene own;
    try {
        own = io::parse_scene_file(scene_file, sets);   // without the app's flow
    } catch (const model::Error&) {
        return;   // no flow of its own, or bad input the full parse reports
    }
    if (own.flow == flow) return;
    const char* named = flow_word(own.flow);
    throw model::Error(scene_file + ": run.flow = \"" + named + "\" is another flow than this app's; run it with suspflow-" +
                        named + ", or remove run.flow from the scene");
}

// "rate 0.02", "stress 0.5" or "3 stages": what the run holds, for its first lines.
std::string held_text(const io::Scene& scene)
{
    char text[64];
    if (scene.stages.size() > 1)
        std::snprintf(text, sizeof text, "%zu stages", scene.stages.size());
    else if (scene.control == model::Control::stress)
        std::snprintf(text, sizeof text, "stress %g", scene.stress);
    else
        std::snprintf(text, sizeof text, "rate %g", scene.rate);
    return text;
}

}  // namespace

int run_flow_app(model::FlowType flow, const char* program_name, int argc, char** argv)
{
    restart_with_one_thread_libraries(argv);
    const char* flow_name = flow_word(flow);
    CLI::App cli{std::string("suspflow: dense suspension rheology in ") + flow_name +
                 " (Seto, Giusteri & Martiniello model). Without a scene file the embedded default scene runs."};
    std::string scene_file;
    std::optional<double> rate, stress, strain, beta3;
    std::optional<std::string> config, out;
    std::optional<long long> seed;
    std::optional<int> threads;
    std::vector<std::string> sets;
    bool overwrite = false, print_schedule = false, resume = false, retune = false, check = false;
    cli.add_option("scene", scene_file, "TOML scene file (default: the embedded default scene)");
    cli.add_option("--rate", rate, "imposed rate eps_dot/eps_dot0 (> 0)");
    cli.add_option("--stress", stress,
                   "imposed stress eps_dot kappa in F_R(0)/a^2 (> 0): stress control, the rate follows (physics.md 8.7)")
        ->excludes("--rate");
    cli.add_option("--strain", strain, "total strain 2 eps_dot t (> 0)");
    if (flow == model::FlowType::mixed)
        cli.add_option("--beta3", beta3, "vorticity parameter, 0 <= beta3 < 1 (0: planar extension; required)");
    cli.add_option("--config", config, "initial configuration file (replaces the generator)");
    cli.add_option("--seed", seed, "generator seed");
    cli.add_option("--threads", threads, "worker threads (0 = all cores)");
    cli.add_option("--out", out, "run folder");
    // One value per --set, so that a scene file after it stays the positional scene.
    cli.add_option("--set", sets, "override any scene key: --set physics.mu=0.5 (repeatable)")->allow_extra_args(false);
    cli.add_flag("--overwrite", overwrite, "allow writing into a non-empty run folder");
    cli.add_flag("--resume", resume,
                 "continue the run in its folder from checkpoint.bin (nothing to do if summary.json exists, "
                 "unless --strain is longer: then the complete run goes on; starts afresh there if it has no checkpoint)");
    cli.add_flag("--retune", retune,
                 "with --resume: continue under the scene's [numerics] where they differ from the checkpoint's "
                 "(run it on a copy of the run folder to compare numerical settings from one state; the run is no "
                 "longer the one left alone)");
    cli.add_flag("--check", check,
                 "validate the scene and its configuration file (or the generator's box), print one line and exit");
    cli.add_flag("--print-schedule", print_schedule, "print the step graph (Graphviz dot) and exit");
    bool help_scene = false;
    cli.add_flag("--help-scene", help_scene, "print every scene key with its type, default and range, and exit");
    bool resolve = false;
    cli.add_flag("--resolve", resolve,
                 "print the scene as the run would use it (every key, overrides applied) as TOML, and exit");
    cli.footer("Exit status: 0 complete (or already complete), 2 bad input or usage, 3 other error, 4 numerical "
               "failure (last good checkpoint written), 73 the run folder is in use by another process, 75 "
               "interrupted by SIGINT/SIGTERM/SIGUSR1 (checkpoint written; rerun with --resume).");
    cli.set_version_flag("--version", std::string(program_name) + " " SUSPFLOW_VERSION " (" SUSPFLOW_BUILD ")");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return cli.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return cli.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return cli.exit(e);
    } catch (const CLI::ParseError& e) {
        // A usage slip is bad input like any other: one line, status 2.
        std::cerr << program_name << ": " << e.what() << " (see " << program_name << " --help)\n";
        return 2;
    }

    if (help_scene) {
        std::cout << io::scene_schema_text();
        return 0;
    }

    // Command-line options become overrides of the scene, applied before validation; a message
    // about one names the option as it was typed.
    std::vector<std::string> overrides = sets;
    std::vector<std::pair<std::string, std::string>> typed;   // override -> the option as typed
    auto from_option = [&](const char* option, const std::string& assignment) {
        overrides.push_back(assignment);
        const auto& given = cli.get_option(option)->results();
        typed.emplace_back(assignment, std::string(option) + " " + (given.empty() ? std::string() : given.back()));
    };
    overrides.push_back(std::string("run.flow=") + toml_string(flow_name));
    if (rate) from_option("--rate", "run.rate=" + number(*rate));
    if (stress) {
        overrides.push_back("run.control=\"stress\"");
        from_option("--stress", "run.stress=" + number(*stress));
    }
    if (strain) from_option("--strain", "run.strain=" + number(*strain));
    if (beta3) from_option("--beta3", "run.beta3=" + number(*beta3));
    if (config) from_option("--config", "particles.config=" + toml_string(*config));
    if (seed) from_option("--seed", "particles.generator.seed=" + number(*seed));
    if (threads) from_option("--threads", "numerics.threads=" + number(*threads));
    if (out) from_option("--out", "output.dir=" + toml_string(*out));
    if (overwrite) overrides.push_back("output.overwrite=true");
    auto as_typed = [&](std::string message) {
        for (const auto& [assignment, option] : typed) {
            const std::string prefix = "--set " + assignment + ":";
            if (message.rfind(prefix, 0) == 0) return option + ":" + message.substr(prefix.size());
        }
        return message;
    };

    io::Scene scene;
    try {
        if (!scene_file.empty()) refuse_another_flow(scene_file, sets, flow);
        scene = scene_file.empty() ? io::parse_scene_text(io::default_scene_text(), "<default scene>", overrides)
                                   : io::parse_scene_file(scene_file, overrides);
    } catch (const model::Error& e) {
        std::cerr << program_name << ": " << as_typed(e.what()) << '\n';
        return 2;
    }

    try {
        if (const auto note = simulation::thicken_thin_generator_box(scene)) std::cerr << program_name << ": " << *note << '\n';
    } catch (const model::Error& e) {
        std::cerr << program_name << ": " << e.what() << '\n';
        return 2;
    }
    if (resolve) {
        std::cout << io::scene_to_toml(scene);
        return 0;
    }
    if (overwrite && resume) {
        std::cerr << program_name << ": --overwrite and --resume exclude each other\n";
        return 2;
    }
    if (retune && !resume) {
        std::cerr << program_name << ": --retune needs --resume\n";
        return 2;
    }
    // A resume under a longer strain than the run was made for continues it (extension.hpp).
    std::optional<simulation::Continuation> longer;
    if (resume) {
        try {
            longer = simulation::continuation(scene);
        } catch (const model::Error& e) {
            std::cerr << program_name << ": " << e.what() << '\n';
            return 2;
        }
    }
    const std::string checkpoint_key = longer ? longer->checkpoint_key : io::checkpoint_scene_key(scene);
    const std::string summary = scene.output.dir + "/summary.json";
    const bool complete = resume && !longer && std::filesystem::exists(summary);
    if (check) {
        try {
            simulation::check_scene_configuration(scene);
            // The folder as a run would find it: occupied needs --resume or --overwrite; it must
            // be writable; a checkpoint to resume must be of this scene (or differ only in
            // [numerics] with --retune).  Nothing is written.
            if (!resume) io::refuse_occupied_run_folder(scene.output.dir, scene.output.overwrite);
            io::check_run_folder_writable(scene.output.dir);
            if (resume && io::has_checkpoint(scene.output.dir)) {
                components::World scratch;
                io::LoopState loop;
                io::load_checkpoint(scene.output.dir, checkpoint_key, scratch, loop, retune);
            }
        } catch (const model::Error& e) {
            std::cerr << program_name << ": " << e.what() << '\n';
            return 2;
        }
        std::printf("%s: scene ok (%s, %s, strain %g) -> %s\n", scene.source.c_str(), flow_name, held_text(scene).c_str(),
                    scene.strain, scene.output.dir.c_str());
        return 0;
    }
    if (complete) {
        std::printf("%s: complete already (%s exists)\n", scene.output.dir.c_str(), summary.c_str());
        return 0;
    }

    try {
        if (!resume) io::refuse_occupied_run_folder(scene.output.dir, scene.output.overwrite);
    } catch (const model::Error& e) {
        std::cerr << program_name << ": " << e.what() << '\n';
        return 2;
    }
    // A bad configuration file (or generator box) is bad input, found before the folder is touched;
    // a run resumed from a checkpoint takes its particles from there instead.
    if (!(resume && io::has_checkpoint(scene.output.dir))) {
        try {
            simulation::check_scene_configuration(scene);
        } catch (const model::Error& e) {
            std::cerr << program_name << ": " << e.what() << '\n';
            return 2;
        }
    }
    // The folder's one owner from here to the process's end, before anything in it is read for a
    // resume or written; --print-schedule touches no folder.
    std::optional<io::RunFolderLock> lock;
    try {
        if (!print_schedule) lock.emplace(scene.output.dir);
    } catch (const io::RunFolderBusy& e) {
        std::cerr << program_name << ": " << e.what() << '\n';
        return io::run_folder_busy_status;
    } catch (const model::Error& e) {
        std::cerr << program_name << ": " << e.what() << '\n';
        return 3;
    }
    if (resume && !longer && std::filesystem::exists(summary)) {   // again under the lock: the holder may just have finished
        std::printf("%s: complete already (%s exists)\n", scene.output.dir.c_str(), summary.c_str());
        return 0;
    }

    try {
        io::Configuration configuration;
        try {   // a bad configuration is bad input, found before the folder is written
            configuration = simulation::starting_configuration(
                scene, resume ? simulation::Start::checkpoint : simulation::Start::scene);
        } catch (const model::Error& e) {
            std::cerr << program_name << ": " << e.what() << '\n';
            return 2;
        }
        const auto sim = std::make_unique<simulation::Simulation>(scene, configuration);
        if (print_schedule) {
            std::cout << sim->program().schedule_dot();
            return 0;
        }
        const components::World& world = sim->world();
        std::cerr << program_name << ": " << flow_name << ", N = " << world.particles.size() << ", "
                  << held_text(scene) << ", strain " << scene.strain << ", kn " << io::resolved_kn(scene) << ", "
                  << sim->threads() << " threads -> " << scene.output.dir << '\n';
        runtime::watch_interrupts();
        simulation::RunOptions options;
        options.resume = resume;
        options.retune = retune;
        if (longer) {
            options.resume_key = longer->checkpoint_key;
            std::cerr << program_name << ": continuing the run of strain " << model::shortest_text(longer->from_strain)
                      << " to strain " << model::shortest_text(scene.strain) << ", averaging from strain "
                      << model::shortest_text(*scene.output.transient) << '\n';
        }
        const auto result = sim->run(std::cerr, options);
        if (result.status == simulation::RunStatus::interrupted) return runtime::run_interrupted_status;
        if (scene.rate == 0) {   // rest: no viscosity to report (physics.md 16)
            std::printf("%s cell at rest: time %.3g (6 pi eta0 a^3/kT), %ld steps, %.1f s -> %s/summary.json\n", flow_name,
                        world.clock.time, result.steps, result.wall_seconds, scene.output.dir.c_str());
            return 0;
        }
        std::printf("%s: kappa/eta0 = %.4g +- %s (strain %.3g, %ld steps, %.1f s) -> %s/summary.json\n", flow_name,
                    result.kappa_mean, two_significant(result.kappa_sem).c_str(), world.clock.time, result.steps,
                    result.wall_seconds, scene.output.dir.c_str());
        return 0;
    } catch (const model::NumericalFailure& e) {
        std::cerr << program_name << ": " << e.what() << '\n';
        return 4;
    } catch (const model::Error& e) {
        std::cerr << program_name << ": " << e.what() << '\n';
        return 3;
    }
}

}  // namespace apps
