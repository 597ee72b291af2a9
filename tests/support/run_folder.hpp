// run_folder.hpp: test helpers for whole runs: a small generated scene in a fresh temporary
// run folder, a World and program for it, and reading files back.
#pragma once

#include "engine/simulation/run.hpp"
#include "engine/io/scene.hpp"
#include "components/world.hpp"
#include "engine/simulation/world_setup.hpp"
#include "engine/simulation/program.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace test_support {

// N = 100 generated at phi = 0.54 in a cubic cell, friction on (mu = 1), checkpoints every
// 0.05 strain, snapshots also as GSD; the folder is emptied.
inline io::Scene small_run_scene(model::FlowType flow, double rate, double strain, const std::string& name)
{
    io::Scene s;
    s.flow = flow;
    s.rate = rate;
    s.strain = strain;
    s.numerics.disp_max = 4e-3;
    io::GeneratorSpec g;
    g.n = 100;
    g.phi = 0.54;
    g.aspect = {1, 1, 1};
    g.seed = 11;
    s.particles.generator = g;
    s.output.interval = 0.01;
    s.output.snapshot_interval = 0.1;
    s.output.checkpoint_interval = 0.05;
    s.output.gsd = true;
    s.output.dir = (std::filesystem::temp_directory_path() / ("suspflow_test_" + name)).string();
    std::filesystem::remove_all(s.output.dir);
    std::filesystem::create_directories(s.output.dir);
    return s;
}

struct RunSetup {
    components::World world;
    std::unique_ptr<runtime::StepProgram> program;
};

inline std::unique_ptr<RunSetup> setup_run(const io::Scene& scene)
{
    auto r = std::make_unique<RunSetup>();
    simulation::setup_world(r->world, scene, simulation::scene_configuration(scene));
    r->program = simulation::make_program(scene, r->world);
    return r;
}

inline std::string read_file(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// summary.json without the lines that measure wall time.
using Row = std::map<std::string, double>;

// timeseries.tsv as one row per output, {column: value}.
inline std::vector<Row> read_series(const std::string& path)
{
    std::istringstream in(test_support::read_file(path));
    std::string line;
    std::vector<std::string> names;
    std::vector<Row> rows;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        std::string f;
        if (names.empty()) {
            while (std::getline(fields, f, '\t')) names.push_back(f);
            continue;
        }
        Row r;
        for (std::size_t k = 0; std::getline(fields, f, '\t'); ++k) r[names.at(k)] = std::stod(f);
        rows.push_back(r);
    }
    return rows;
}

inline std::string summary_without_wall_time(const std::string& dir)
{
    std::istringstream in(read_file(dir + "/summary.json"));
    std::string line, out;
    while (std::getline(in, line))
        if (line.find("wall_seconds") == std::string::npos) out += line + "\n";
    return out;
}

}  // namespace test_support
