// Smoke run: N = 100, rate 0.02, disp_max 2e-3, both flows (shear to strain 1, extension to 2,
// across the first Kraynik-Reinelt remap at 1.925), through the whole run loop and output; kappa
// finite, positive and above the solvent value 2 eta0, maximum overlap below 0.05 a, run folder
// complete.
#include "engine/packing/packing.hpp"
#include "engine/simulation/run.hpp"
#include "engine/simulation/world_setup.hpp"
#include "engine/simulation/program.hpp"
#include "tests/support/run_folder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>

namespace {

void smoke(model::FlowType flow, const std::string& name)
{
    io::Scene scene;
    scene.flow = flow;
    scene.rate = 0.02;
    scene.strain = flow == model::FlowType::extension ? 2.0 : 1.0;
    scene.numerics.disp_max = 2e-3;   // half the steps of the default; still a full physics run
    io::GeneratorSpec g;
    g.n = 100;
    g.phi = 0.54;
    g.aspect = {1, 1, 1};
    g.seed = 3;
    scene.particles.generator = g;
    scene.output.dir = (std::filesystem::temp_directory_path() / ("suspflow_smoke_" + name)).string();
    scene.output.overwrite = true;
    std::filesystem::remove_all(scene.output.dir);
    std::filesystem::create_directories(scene.output.dir);

    components::World world;
    simulation::setup_world(world, scene, simulation::scene_configuration(scene));
    auto program = simulation::make_program(scene, world);
    std::ostringstream log;
    const auto r = simulation::run(scene, world, *program, log);
    EXPECT_TRUE(std::isfinite(r.kappa_mean));
    EXPECT_GT(r.kappa_mean, 2.0);
    EXPECT_LT(r.max_overlap, 0.05);
    EXPECT_NEAR(world.clock.time, scene.strain, 1e-12);
    if (flow == model::FlowType::extension) {
        EXPECT_EQ(world.cell.remaps, 1) << "the run crosses the first remap";
    }
    for (const char* f : {"timeseries.tsv", "summary.json", "scene.toml", "snapshots.xyz"})
        EXPECT_TRUE(std::filesystem::exists(scene.output.dir + "/" + f)) << f;
    // summary.json says which path the solves took: the default solver switches by cost, so its
    // latest limit is positive, and the counters are the run's own.
    const std::string summary = test_support::read_file(scene.output.dir + "/summary.json");
    EXPECT_GT(world.linear.switch_limit, 0);
    EXPECT_GT(world.linear.solves + world.linear.pcg_solves, 0u);
    for (const auto& [key, value] : {std::pair<std::string, std::uint64_t>{"direct_solves", world.linear.solves},
                                     {"pcg_solves", world.linear.pcg_solves},
                                     {"switch_limit", static_cast<std::uint64_t>(world.linear.switch_limit)}})
        EXPECT_NE(summary.find("\"" + key + "\": " + std::to_string(value) + ","), std::string::npos) << key;
    std::filesystem::remove_all(scene.output.dir);
}

TEST(SmokeRun, ShortShearRunGivesThickerThanSolventViscosityWithSmallOverlaps)
{
    smoke(model::FlowType::shear, "shear");
}

TEST(SmokeRun, ShortExtensionRunGivesThickerThanSolventViscosityWithSmallOverlaps)
{
    smoke(model::FlowType::extension, "extension");
}

}  // namespace
