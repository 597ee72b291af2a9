#include "engine/simulation/extension.hpp"

#include "engine/io/checkpoint.hpp"
#include "engine/io/file_io.hpp"
#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace simulation {

namespace {

// The value of `name` in table [table] of a resolved scene's TOML, if it is there.
std::optional<double> table_number(const std::string& toml, const std::string& table, const std::string& name)
{
    std::istringstream in(toml);
    std::string line;
    bool inside = false;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] == '[') {
            inside = line == "[" + table + "]";
            continue;
        }
        if (inside && line.rfind(name + " = ", 0) == 0) return std::strtod(line.c_str() + name.size() + 3, nullptr);
    }
    return std::nullopt;
}

}  // namespace

std::optional<Continuation> continuation(io::Scene& scene)
{
    namespace fs = std::filesystem;
    const std::string& dir = scene.output.dir;
    std::error_code ec;
    if (!io::has_checkpoint(dir)) {
        // A complete folder without an end state (checkpoint.bin) cannot be continued.
        const std::string recorded = dir + "/scene.toml";
        if (!fs::exists(dir + "/summary.json", ec) || !fs::exists(recorded, ec)) return std::nullopt;
        const auto strain = table_number(io::file_bytes(recorded), "run", "strain");
        if (strain && *strain != scene.strain)
            throw model::Error("run.strain = " + model::shortest_text(scene.strain) + ": " + dir + " is complete at strain " +
                               model::shortest_text(*strain) + " and keeps no end state (checkpoint.bin) to continue; start a new run folder");
        return std::nullopt;
    }
    const std::string stored = io::checkpoint_scene_record(dir);
    const auto strain = table_number(stored, "run", "strain");
    if (!strain || *strain == scene.strain) return std::nullopt;
    if (!scene.stages.empty())
        throw model::Error("run.strain: " + dir + " holds a sequence of stages, whose strain is its stages'; a sequence cannot be extended");
    const auto transient = table_number(stored, "output", "transient");
    const double window = transient ? *transient : 0.5 * *strain;
    if (scene.output.transient && *scene.output.transient != window)
        throw model::Error("output.transient = " + model::shortest_text(*scene.output.transient) + ": " + dir +
                           " averages from strain " + model::shortest_text(window) + " and a longer run keeps that window; expected transient = " +
                           model::shortest_text(window));
    io::Scene first = scene;   // the scene the checkpoint was written under
    first.strain = *strain;
    first.output.transient = transient;
    scene.output.transient = window;
    return Continuation{io::checkpoint_scene_key(first), *strain};
}

}  // namespace simulation
