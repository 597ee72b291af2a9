// extension_test.cpp: a complete run resumed under a longer strain goes on as the run made that
// long from the start (with the first run's averaging window): the same time series, snapshots,
// microstructure, summary (but wall time) and final state, in simple shear and in planar
// extension across a Kraynik-Reinelt remap.  A resume that cannot continue says why in one line.
#include "engine/io/checkpoint.hpp"
#include "engine/model/error.hpp"
#include "engine/simulation/extension.hpp"
#include "tests/support/run_folder.hpp"

#include <gtest/gtest.h>

namespace {

using model::FlowType;
namespace fs = std::filesystem;
using test_support::read_file;

std::string state_bytes(const components::World& world)
{
    components::World w = world;
    w.linear.seconds_assemble = w.linear.seconds_analyse = w.linear.seconds_factorise = 0;
    w.linear.seconds_solve = w.linear.seconds_pcg = 0;
    return io::serialize_checkpoint(w, io::LoopState{}, "");
}

std::string run_scene(const io::Scene& scene, const simulation::RunOptions& options = {})
{
    auto r = test_support::setup_run(scene);
    std::ostringstream log;
    const auto result = simulation::run(scene, r->world, *r->program, log, options);
    EXPECT_EQ(result.status, simulation::RunStatus::complete);
    return state_bytes(r->world);
}

void expect_extension_is_the_longer_run(FlowType flow, double rate, double first, double longer, const std::string& name)
{
    io::Scene whole = test_support::small_run_scene(flow, rate, longer, name + "_whole");
    whole.output.transient = 0.5 * first;   // the first run's default window
    const std::string a = run_scene(whole);

    io::Scene parts = test_support::small_run_scene(flow, rate, first, name + "_parts");
    run_scene(parts);
    ASSERT_TRUE(fs::exists(parts.output.dir + "/checkpoint.bin")) << "a complete run keeps its end state";
    EXPECT_FALSE(fs::exists(parts.output.dir + "/checkpoint.prev.bin"));

    parts.strain = longer;
    const auto c = simulation::continuation(parts);
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(c->from_strain, first);
    ASSERT_TRUE(parts.output.transient.has_value());
    EXPECT_EQ(*parts.output.transient, 0.5 * first);
    simulation::RunOptions options;
    options.resume = true;
    options.resume_key = c->checkpoint_key;
    const std::string b = run_scene(parts, options);

    EXPECT_TRUE(a == b) << "final states differ";
    for (const char* f : {"timeseries.tsv", "snapshots.xyz", "snapshots.gsd", "pair_distribution_lab.tsv", "pair_distribution_principal.tsv",
                          "contact_angles.tsv"})
        EXPECT_TRUE(read_file(whole.output.dir + "/" + f) == read_file(parts.output.dir + "/" + f)) << f;
    EXPECT_EQ(test_support::summary_without_wall_time(whole.output.dir),
              test_support::summary_without_wall_time(parts.output.dir));
    if (!::testing::Test::HasFailure()) {
        fs::remove_all(whole.output.dir);
        fs::remove_all(parts.output.dir);
    }
}

TEST(Extension, AShearRunResumedToALongerStrainIsTheLongerRunBitwise)
{
    expect_extension_is_the_longer_run(FlowType::shear, 0.05, 0.2, 0.3, "extend_shear");
}

// The first run ends before the remap (strain 0.96), the continuation crosses it.
TEST(Extension, AnExtensionRunContinuedAcrossTheRemapIsTheLongerRunBitwise)
{
    expect_extension_is_the_longer_run(FlowType::extension, 0.02, 0.9, 1.1, "extend_extension");
}

TEST(Extension, TheSameStrainIsNoContinuation)
{
    io::Scene s = test_support::small_run_scene(FlowType::shear, 0.05, 0.05, "extend_same");
    run_scene(s);
    EXPECT_FALSE(simulation::continuation(s).has_value());
    fs::remove_all(s.output.dir);
}

TEST(Extension, AnotherAveragingWindowIsRefusedNamingTheKeyAndTheWindow)
{
    io::Scene s = test_support::small_run_scene(FlowType::shear, 0.05, 0.05, "extend_window");
    run_scene(s);
    s.strain = 0.1;
    s.output.transient = 0.05;
    try {
        simulation::continuation(s);
        FAIL() << "another transient was accepted";
    } catch (const model::Error& e) {
        EXPECT_NE(std::string(e.what()).find("output.transient = 0.05"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("expected transient = 0.025"), std::string::npos) << e.what();
    }
    fs::remove_all(s.output.dir);
}

TEST(Extension, ACompleteRunWithoutItsEndStateIsRefusedForALongerStrain)
{
    io::Scene s = test_support::small_run_scene(FlowType::shear, 0.05, 0.05, "extend_no_end_state");
    run_scene(s);
    fs::remove(s.output.dir + "/checkpoint.bin");   // as an older build left it
    s.strain = 0.1;
    try {
        simulation::continuation(s);
        FAIL() << "a run without its end state was continued";
    } catch (const model::Error& e) {
        EXPECT_NE(std::string(e.what()).find("keeps no end state"), std::string::npos) << e.what();
    }
    fs::remove_all(s.output.dir);
}

TEST(Extension, AShorterStrainThanTheStateIsRefused)
{
    io::Scene s = test_support::small_run_scene(FlowType::shear, 0.05, 0.1, "extend_shorter");
    run_scene(s);
    s.strain = 0.05;
    const auto c = simulation::continuation(s);
    ASSERT_TRUE(c.has_value());
    simulation::RunOptions options;
    options.resume = true;
    options.resume_key = c->checkpoint_key;
    auto r = test_support::setup_run(s);
    std::ostringstream log;
    EXPECT_THROW(simulation::run(s, r->world, *r->program, log, options), model::Error);
    fs::remove_all(s.output.dir);
}

}  // namespace
