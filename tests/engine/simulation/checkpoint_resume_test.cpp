// checkpoint_resume_test.cpp: a run stopped at a random step (as by SIGINT: finish the step,
// checkpoint, return) and resumed in a fresh World and program (as a new process would) gives
// bitwise the same time series, snapshots, microstructure, summary (but wall time) and final
// state as the run without interruption; in simple shear and in planar extension across a
// Kraynik-Reinelt remap, with friction.  The checkpoint format refuses damage with the reason
// and falls back to the previous checkpoint.  The random step is printed; SUSPFLOW_TEST_SEED
// repeats it.
#include "engine/io/checkpoint.hpp"
#include "engine/model/error.hpp"
#include "engine/io/scene_parser.hpp"
#include "engine/model/units.hpp"
#include "tests/support/run_folder.hpp"

#include "engine/model/cell_geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <random>
#include <tuple>

#include <unistd.h>

namespace {

using model::FlowType;
namespace fs = std::filesystem;
using test_support::read_file;

std::uint32_t test_seed()
{
    if (const char* s = std::getenv("SUSPFLOW_TEST_SEED")) return static_cast<std::uint32_t>(std::strtoul(s, nullptr, 10));
    return std::random_device{}();
}

// The world's state as bytes, leaving out the wall-clock timers.
std::string state_bytes(const components::World& world)
{
    components::World w = world;
    w.linear.seconds_assemble = w.linear.seconds_analyse = w.linear.seconds_factorise = 0;
    w.linear.seconds_solve = w.linear.seconds_pcg = 0;
    return io::serialize_checkpoint(w, io::LoopState{}, "");
}

struct Outcome {
    std::string state;
    long steps = 0;
    double remaps = 0;
};

Outcome run_whole(const io::Scene& scene)
{
    auto r = test_support::setup_run(scene);
    std::ostringstream log;
    const auto result = simulation::run(scene, r->world, *r->program, log);
    EXPECT_EQ(result.status, simulation::RunStatus::complete);
    return {state_bytes(r->world), result.steps, static_cast<double>(r->world.cell.remaps)};
}

// Resumes the run of `scene` from its folder's checkpoint in a fresh setup (as a new process
// would) and runs it to the end.
std::pair<std::unique_ptr<test_support::RunSetup>, simulation::RunResult> resume_to_end(const io::Scene& scene)
{
    auto r = test_support::setup_run(scene);
    simulation::RunOptions options;
    options.resume = true;
    std::ostringstream log;
    const auto result = simulation::run(scene, r->world, *r->program, log, options);
    EXPECT_EQ(result.status, simulation::RunStatus::complete);
    return {std::move(r), result};
}

// Stops after `stop_step` steps, then resumes in a fresh setup; returns the final state.
Outcome run_interrupted(const io::Scene& scene, long stop_step, double* stopped_at, std::int64_t* remaps_at_stop)
{
    {
        auto r = test_support::setup_run(scene);
        simulation::RunOptions options;
        options.stop_requested = [&w = r->world, stop_step] { return w.clock.step >= stop_step; };
        std::ostringstream log;
        const auto result = simulation::run(scene, r->world, *r->program, log, options);
        EXPECT_EQ(result.status, simulation::RunStatus::interrupted);
        EXPECT_TRUE(fs::exists(scene.output.dir + "/checkpoint.bin"));
        EXPECT_FALSE(fs::exists(scene.output.dir + "/summary.json"));
        *stopped_at = r->world.clock.time;
        *remaps_at_stop = r->world.cell.remaps;
    }
    const auto [r, result] = resume_to_end(scene);
    EXPECT_DOUBLE_EQ(result.resumed_from, *stopped_at);
    return {state_bytes(r->world), result.steps, static_cast<double>(r->world.cell.remaps)};
}

void expect_same_run(FlowType flow, double rate, double strain, const std::string& name, double stop_before,
                     model::Solver solver = model::Solver::pcg, int switch_iterations = 50,
                     double stiffness_window = 0.1, double beta3 = 0.0,
                     const std::function<void(io::Scene&)>& adjust = {})
{
    io::Scene whole = test_support::small_run_scene(flow, rate, strain, name + "_whole");
    io::Scene parts = test_support::small_run_scene(flow, rate, strain, name + "_parts");
    if (adjust)
        for (io::Scene* s : {&whole, &parts}) adjust(*s);
    if (flow == FlowType::mixed)
        for (io::Scene* s : {&whole, &parts}) {   // the mixed cell's starting rectangle, the same volume
            const double ratio = model::mixed_aspect(beta3);
            s->beta3 = beta3;
            s->particles.generator->aspect = {std::sqrt(ratio), 1 / std::sqrt(ratio), 1};
            s->numerics.dt_max = 1e-3;   // the displacement rule alone: a shorter test across the remap
        }
    whole.numerics.solver = parts.numerics.solver = solver;
    whole.numerics.switch_iterations = parts.numerics.switch_iterations = switch_iterations;
    whole.physics.stiffness_window = parts.physics.stiffness_window = stiffness_window;
    const Outcome a = run_whole(whole);
    const std::string summary = test_support::read_file(whole.output.dir + "/summary.json");
    EXPECT_EQ(summary.find("\"stiffness_adjustments\": 0,"), std::string::npos) << "the stiffness feedback moved kn";

    // A random step in the part of the run before `stop_before` (and after the first output),
    // and before the last step: a stop requested after the last step finds the run complete.
    std::mt19937 rng(test_seed());
    const long last = std::min(static_cast<long>(stop_before / strain * static_cast<double>(a.steps)), a.steps - 1);
    const long stop_step = std::uniform_int_distribution<long>(a.steps / 20 + 1, std::max(last, a.steps / 20 + 2))(rng);
    std::cout << name << ": interrupted after step " << stop_step << " of " << a.steps << '\n';
    double stopped_at = 0;
    std::int64_t remaps_at_stop = -1;
    const Outcome b = run_interrupted(parts, stop_step, &stopped_at, &remaps_at_stop);

    EXPECT_EQ(a.steps, b.steps);
    EXPECT_TRUE(a.state == b.state) << "final states differ (stopped at step " << stop_step << ")";
    for (const char* f : {"timeseries.tsv", "snapshots.xyz", "snapshots.gsd", "pair_distribution_lab.tsv", "pair_distribution_principal.tsv",
                          "contact_angles.tsv"})
        EXPECT_TRUE(read_file(whole.output.dir + "/" + f) == read_file(parts.output.dir + "/" + f)) << f;
    EXPECT_EQ(test_support::summary_without_wall_time(whole.output.dir),
              test_support::summary_without_wall_time(parts.output.dir));
    EXPECT_FALSE(fs::exists(parts.output.dir + "/checkpoint.prev.bin")) << "a complete run keeps only its end state";
    if (flow != FlowType::shear) {
        EXPECT_GE(a.remaps, 1) << "the run must cross a Kraynik-Reinelt remap";
        EXPECT_EQ(remaps_at_stop, 0) << "interrupted before the remap (at strain " << stopped_at << ")";
        EXPECT_EQ(b.remaps, a.remaps) << "and resumed across it";
    }
    fs::remove_all(whole.output.dir);
    fs::remove_all(parts.output.dir);
}

TEST(CheckpointResume, ShearInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_shear", 0.3);
}

// The stick-slip iteration's re-solves carry their warm starts into the next step.
TEST(CheckpointResume, ShearWithTheStickSlipIterationInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_stick_slip", 0.3, model::Solver::pcg, 50, 0.1, 0.0,
                    [](io::Scene& s) { s.numerics.stick_slip_iterations = 5; });
}

// Thermal forces at F_R(0) = 10 kT / a with explicit springs and a fixed step.
void with_thermal_forces(io::Scene& s)
{
    s.physics.brownian = true;
    s.physics.repulsion_strength = 10;
    s.numerics.contact_integrator = model::ContactIntegrator::explicit_springs;
    s.numerics.fixed_dt = 2e-4;
}

// The thermal forces' random numbers are addressed by the step: a resumed run draws the same ones.
TEST(CheckpointResume, BrownianShearInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 10, 0.1, "resume_brownian", 0.1, model::Solver::pcg, 50, 0.03, 0.0,
                    with_thermal_forces);
}

// At rest (rate 0) the solve keeps the units of Pe = 1 across the resume.
TEST(CheckpointResume, BrownianSuspensionAtRestInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0, 0.05, "resume_brownian_rest", 0.05, model::Solver::pcg, 50, 0.03, 0.0,
                    with_thermal_forces);
}

// Rolling and twisting springs (physics.md 5.8) are part of the state: a resume carries them.
TEST(CheckpointResume, ShearWithRollingAndTwistingResistanceInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_rolling", 0.3, model::Solver::pcg, 50, 0.1, 0.0,
                    [](io::Scene& s) { s.physics.mu_rolling = s.physics.mu_twisting = 0.1; });
}

// ... and across the mixed cell's remap, where the neighbour list is rebuilt.
TEST(CheckpointResume, MixedFlowWithRollingResistanceInterruptedMidPeriodRepeatsTheRunAcrossTheRemapBitwise)
{
    expect_same_run(FlowType::mixed, 0.02, 2.1, "resume_mixed_rolling", 1.95, model::Solver::pcg, 50, 0.1, 0.3,
                    [](io::Scene& s) { s.physics.mu_rolling = 0.1; });
}

TEST(CheckpointResume, ExtensionInterruptedMidPeriodRepeatsTheRunAcrossTheRemapBitwise)
{
    expect_same_run(FlowType::extension, 0.02, 2.0, "resume_extension", 1.85);
}

TEST(CheckpointResume, MixedFlowInterruptedMidPeriodRepeatsTheRunAcrossTheRemapBitwise)
{
    // beta3 = 0.3: the period is a strain of 2 eps_p / sqrt(0.91) = 2.018.
    expect_same_run(FlowType::mixed, 0.02, 2.1, "resume_mixed", 1.95, model::Solver::pcg, 50, 0.1, 0.3);
}

// Stress control: the rate of the state and the solves' rate-free warm starts come back.
TEST(CheckpointResume, StressControlledShearInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.2, "resume_shear_stress", 0.2, model::Solver::pcg, 50, 0.1, 0.0,
                    [](io::Scene& s) {
                        s.control = model::Control::stress;
                        s.stress = 0.1;
                        s.rate = model::stress_start_rate(s.stress);
                    });
}

// A sequence of a rate, a stress and a rate: the stop may fall in any stage.
TEST(CheckpointResume, SequenceOfRateAndStressStagesInterruptedRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_sequence", 0.3, model::Solver::pcg, 50, 0.1, 0.0,
                    [](io::Scene& s) {
                        s.stages = {{model::Control::rate, 0.05, 0.1, {}},
                                    {model::Control::stress, 0.1, 0.1, {}},
                                    {model::Control::rate, 0.02, 0.1, 0.05}};
                    });
}

// The stiffness feedback adjusts kn, kt every three outputs, so the stop falls inside a window
// and the resumed run must take that window's maxima from the checkpoint.
TEST(CheckpointResume, StiffnessFeedbackAdjustingEveryThreeOutputsRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_shear_feedback", 0.3, model::Solver::pcg, 50, 0.03);
}

// The automatic solver switches from block-Jacobi to the factor within the run (switch 50).
TEST(CheckpointResume, AutomaticSolverInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_shear_automatic", 0.3, model::Solver::automatic);
}

// The same with the switch by cost (the default): the model reads the pattern's analysis, which
// the resumed run redoes.
TEST(CheckpointResume, AutomaticSolverSwitchingByCostRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_shear_automatic_cost", 0.3, model::Solver::automatic, 0);
}

// The block-Jacobi solver carries only its warm starts from step to step.
TEST(CheckpointResume, BlockJacobiShearInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_shear_block_jacobi", 0.3, model::Solver::block_jacobi);
}

// The incomplete-Cholesky solver carries the matrix its factor was computed from and the factor's
// age: the resumed run computes the same factor and renews it at the same solve.
TEST(CheckpointResume, IncompleteCholeskyShearInterruptedAtARandomStepRepeatsTheRunBitwise)
{
    expect_same_run(FlowType::shear, 0.05, 0.3, "resume_shear_incomplete_cholesky", 0.3, model::Solver::incomplete_cholesky);
}

// A run folder interrupted by an older build (tests/data/checkpoint_v<version>, N = 30, shear),
// copied to a fresh folder: its checkpoint as loaded, and the run resumed from it to the end.
struct OldRun {
    fs::path dir;
    std::unique_ptr<test_support::RunSetup> loaded, resumed;
    simulation::RunResult result;
    std::string bytes, rewritten;   // the file, and the state as loaded written by this build
};

// Those builds had explicit springs without a spring bound on dt and kn "auto" by the rate rule:
// the resumed run says so, as a user's would.
const std::vector<std::string> before_version_five = {"numerics.contact_integrator=explicit",
                                                      "numerics.spring_dt_bound=0", "physics.auto_stiffness=rate"};

OldRun resume_old_run(std::uint32_t version, std::vector<std::string> overrides = {})
{
    OldRun o;
    const std::string name = "checkpoint_v" + std::to_string(version);
    o.dir = fs::temp_directory_path() / ("suspflow_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(o.dir);
    fs::copy(fs::path(SUSPFLOW_SOURCE_DIR) / "tests/data" / name, o.dir);
    const std::string bytes = read_file((o.dir / "checkpoint.bin").string());
    EXPECT_GE(bytes.size(), 12u);
    std::uint32_t found = 0;
    std::memcpy(&found, bytes.data() + 8, 4);
    EXPECT_EQ(found, version);
    overrides.push_back("output.dir=" + o.dir.string());
    if (version < 9) overrides.push_back("numerics.stick_slip_iterations=0");   // those builds decided stick and slip after the step
    const io::Scene scene = io::parse_scene_file((o.dir / "scene.toml").string(), overrides);
    o.loaded = test_support::setup_run(scene);
    io::LoopState loop;
    io::parse_checkpoint(bytes, name, io::checkpoint_scene_key(scene), o.loaded->world, loop);
    // The key as that build wrote it (this build adds lines and writes numbers shortest).
    o.rewritten = io::serialize_checkpoint(o.loaded->world, loop, io::checkpoint_scene_record(o.dir.string()));
    o.bytes = bytes;
    std::tie(o.resumed, o.result) = resume_to_end(scene);
    EXPECT_TRUE(fs::exists(o.dir / "summary.json"));
    return o;
}

// A run interrupted by an early build (format version 1, before the per-stage warm
// starts; stopped at step 309) resumes with this build: the upgrade keeps the runs in progress.
// Its stage warm starts load empty, so the first solves start from the last total velocity, as
// that build's did.
TEST(CheckpointResume, AVersionOneCheckpointStillResumes)
{
    const OldRun o = resume_old_run(1, before_version_five);
    EXPECT_EQ(o.loaded->world.clock.step, 309);
    for (const auto& warm : o.loaded->world.linear.warm_stage) EXPECT_EQ(warm.size(), 0);
    EXPECT_EQ(o.loaded->world.linear.warm_total.size(), 6 * 30);
    EXPECT_NEAR(o.result.resumed_from, 0.186427, 1e-6);
    for (const auto& warm : o.resumed->world.linear.warm_stage) EXPECT_EQ(warm.size(), 6 * 30) << "both stages solved since";
    fs::remove_all(o.dir);
}

// A run of the reduced study's build (0.3.0, format version 3, solver auto switching by cost;
// stopped by SIGTERM at step 678) resumes: the cost model's inputs load, the latest limit (new in
// version 4) loads as 0 and is set again by the next block-Jacobi solve.
TEST(CheckpointResume, AVersionThreeCheckpointStillResumes)
{
    const OldRun o = resume_old_run(3, before_version_five);
    EXPECT_EQ(o.loaded->world.clock.step, 678);
    EXPECT_GT(o.loaded->world.linear.factor_flops, 0);
    EXPECT_GT(o.loaded->world.linear.factor_entries, 0);
    EXPECT_EQ(o.loaded->world.linear.switch_limit, 0);
    EXPECT_NEAR(o.result.resumed_from, 0.386829, 1e-6);
    EXPECT_GT(o.resumed->world.linear.switch_limit, 0);
    EXPECT_GT(o.resumed->world.linear.pcg_solves, o.loaded->world.linear.pcg_solves);
    fs::remove_all(o.dir);
}

// A mixed-flow run (beta3 0.5, N 60, implicit springs, the stiffness feedback, rolling and
// twisting resistance mu_r 0.5, mu_w 0.1) stopped by SIGTERM at step 1181 in the current format:
// this build reads every field of it and writes the same bytes back, so the layout a build writes
// is the one the fixture pins; the run then resumes to its end.
TEST(CheckpointResume, ACurrentFormatCheckpointLoadsAndIsWrittenBackByteForByte)
{
    const OldRun o = resume_old_run(9);
    EXPECT_EQ(o.loaded->world.clock.step, 1181);
    EXPECT_EQ(o.loaded->world.cell.kind, components::CellKind::mixed);
    EXPECT_EQ(o.loaded->world.cell.beta3, 0.5);
    EXPECT_GE(o.loaded->world.linear.analysed_version, 1u) << "a pattern of the run";
    EXPECT_FALSE(o.loaded->world.linear.preconditioner_values.empty()) << "the incomplete-Cholesky factor's matrix";
    const auto& rolling = o.loaded->world.rolling;
    EXPECT_TRUE(rolling.enabled);
    EXPECT_EQ(rolling.size(), o.loaded->world.pairs.size());
    EXPECT_GT(rolling.roll.cwiseAbs().maxCoeff(), 0.0) << "wound rolling springs";
    EXPECT_TRUE(o.rewritten == o.bytes) << "the layout written differs from the fixture's";
    EXPECT_GT(o.result.resumed_from, 0.2);
    fs::remove_all(o.dir);
}

// The same scene without rolling resistance stopped at strain 0.2478 by a build of format version
// 8, before the rolling springs: its scene has none, and the run resumes to its end.
TEST(CheckpointResume, AVersionEightCheckpointStillResumes)
{
    const OldRun o = resume_old_run(8);
    EXPECT_EQ(o.loaded->world.clock.step, 1605);
    EXPECT_FALSE(o.loaded->world.rolling.enabled);
    EXPECT_FALSE(o.loaded->world.linear.preconditioner_values.empty()) << "the incomplete-Cholesky factor's matrix";
    EXPECT_GE(o.loaded->world.linear.preconditioner_age, 1);
    EXPECT_NEAR(o.result.resumed_from, 0.2488, 1e-4);
    fs::remove_all(o.dir);
}

// The same scene stopped at strain 0.2478 by a build of format version 7, before the incomplete
// Cholesky preconditioner: none loads, the next solve computes one, and the run resumes to its end.
TEST(CheckpointResume, AVersionSevenCheckpointStillResumes)
{
    const OldRun o = resume_old_run(7);
    EXPECT_EQ(o.loaded->world.clock.step, 1239);
    EXPECT_TRUE(o.loaded->world.linear.preconditioner_values.empty());
    EXPECT_NEAR(o.result.resumed_from, 0.2478, 1e-4);
    EXPECT_FALSE(o.resumed->world.linear.preconditioner_values.empty());
    fs::remove_all(o.dir);
}

// The same scene stopped at strain 0.2286 by a build of format version 6, before the pattern of
// the latest analysis was kept: it loads as none, and the run resumes to its end.
TEST(CheckpointResume, AVersionSixCheckpointStillResumes)
{
    const OldRun o = resume_old_run(6);
    EXPECT_EQ(o.loaded->world.clock.step, 1143);
    EXPECT_EQ(o.loaded->world.linear.analysed_version, ~std::uint64_t{0});
    EXPECT_NEAR(o.result.resumed_from, 0.2286, 1e-4);
    fs::remove_all(o.dir);
}

class CheckpointFormat : public ::testing::Test {
protected:
    void SetUp() override
    {
        // One folder per test: ctest runs the tests of this fixture side by side.
        const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
        scene = test_support::small_run_scene(FlowType::shear, 0.05, 0.1, "format_" + test);
        setup = test_support::setup_run(scene);
        std::ostringstream log;
        simulation::RunOptions options;
        options.stop_requested = [&w = setup->world] { return w.clock.step >= 40; };
        simulation::run(scene, setup->world, *setup->program, log, options);
        key = io::checkpoint_scene_key(scene);
        bytes = read_file(scene.output.dir + "/checkpoint.bin");
    }
    void TearDown() override { fs::remove_all(scene.output.dir); }

    std::string load_error(const std::string& damaged)
    {
        auto fresh = test_support::setup_run(scene);
        io::LoopState loop;
        try {
            io::parse_checkpoint(damaged, "ck", key, fresh->world, loop);
        } catch (const model::Error& e) {
            return e.what();
        }
        return "";
    }

    io::Scene scene;
    std::unique_ptr<test_support::RunSetup> setup;
    std::string key, bytes;
};

TEST_F(CheckpointFormat, RoundTripGivesTheSameBytes)
{
    auto fresh = test_support::setup_run(scene);
    io::LoopState loop;
    io::parse_checkpoint(bytes, "ck", key, fresh->world, loop);
    EXPECT_EQ(fresh->world.clock.step, 40);
    EXPECT_GT(fresh->world.pairs.size(), 0u);
    EXPECT_TRUE(io::serialize_checkpoint(fresh->world, loop, key) == bytes);
}

// The feedback's state (physics.md 8.6) in the middle of a window comes back field by field.
TEST_F(CheckpointFormat, TheStiffnessFeedbackStateRoundTrips)
{
    components::World& w = setup->world;
    w.stiffness = {1.7e5, 6.1e4, 0.09, 0.0041, 0.0033, 7};
    w.stress.max_stretch = 0.0029;
    io::LoopState loop;
    const std::string written = io::serialize_checkpoint(w, loop, key);
    auto fresh = test_support::setup_run(scene);
    io::parse_checkpoint(written, "ck", key, fresh->world, loop);
    const auto& k = fresh->world.stiffness;
    EXPECT_EQ(k.kn, 1.7e5);
    EXPECT_EQ(k.kt, 6.1e4);
    EXPECT_EQ(k.window_start, 0.09);
    EXPECT_EQ(k.largest_overlap, 0.0041);
    EXPECT_EQ(k.largest_stretch, 0.0033);
    EXPECT_EQ(k.adjustments, 7u);
    EXPECT_EQ(fresh->world.stress.max_stretch, 0.0029);
}

TEST_F(CheckpointFormat, DamageIsRefusedWithTheReason)
{
    std::string flipped = bytes;
    flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x10);
    EXPECT_NE(load_error(flipped).find("checksum mismatch"), std::string::npos) << load_error(flipped);
    EXPECT_NE(load_error(bytes.substr(0, bytes.size() - 100)).find("truncated"), std::string::npos);
    EXPECT_NE(load_error(bytes.substr(0, 20)).find("shorter than the header"), std::string::npos);
    EXPECT_NE(load_error("junk" + bytes).find("wrong magic"), std::string::npos);
    std::string version = bytes;
    version[8] = static_cast<char>(io::checkpoint_format_version + 1);   // a newer build's file
    const std::string newer = "format version " + std::to_string(io::checkpoint_format_version + 1);
    EXPECT_NE(load_error(version).find(newer), std::string::npos) << load_error(version);
}

TEST_F(CheckpointFormat, AnotherSceneIsRefusedNamingTheLine)
{
    io::Scene other = scene;
    other.physics.mu_static = other.physics.mu_dynamic = 0.5;
    key = io::checkpoint_scene_key(other);
    const std::string e = load_error(bytes);
    EXPECT_NE(e.find("written for another scene"), std::string::npos) << e;
    EXPECT_NE(e.find("mu_static"), std::string::npos) << e;
}

// --retune: other numerics load (the state carries on under them); any other key stays refused.
TEST_F(CheckpointFormat, OtherNumericsLoadOnlyWhenRetuned)
{
    io::Scene tuned = scene;
    tuned.numerics.solver_tolerance = 1e-4;
    tuned.numerics.dt_max = 1e-4;
    const std::string tuned_key = io::checkpoint_scene_key(tuned);
    auto fresh = test_support::setup_run(tuned);
    io::LoopState loop;
    try {
        io::parse_checkpoint(bytes, "ck", tuned_key, fresh->world, loop);
        ADD_FAILURE() << "other numerics loaded without retuning";
    } catch (const model::SceneMismatch& e) {
        EXPECT_NE(std::string(e.what()).find("written for another scene"), std::string::npos) << e.what();
    }
    io::parse_checkpoint(bytes, "ck", tuned_key, fresh->world, loop, true);
    EXPECT_EQ(fresh->world.clock.step, 40);
    EXPECT_TRUE(fresh->world.particles.position == setup->world.particles.position);

    tuned.physics.mu_static = tuned.physics.mu_dynamic = 0.5;
    try {
        io::parse_checkpoint(bytes, "ck", io::checkpoint_scene_key(tuned), fresh->world, loop, true);
        ADD_FAILURE() << "another physics loaded under --retune";
    } catch (const model::SceneMismatch& e) {
        EXPECT_NE(std::string(e.what()).find("mu_static"), std::string::npos) << e.what();
    }
}

TEST_F(CheckpointFormat, ADamagedNewestFallsBackToThePreviousCheckpoint)
{
    const std::string dir = scene.output.dir;
    io::write_checkpoint(dir, bytes);                           // bytes become checkpoint.prev.bin
    io::write_checkpoint(dir, bytes.substr(0, bytes.size() / 3));  // a torn newest
    auto fresh = test_support::setup_run(scene);
    io::LoopState loop;
    EXPECT_EQ(io::load_checkpoint(dir, key, fresh->world, loop), dir + "/checkpoint.prev.bin");
    EXPECT_EQ(fresh->world.clock.step, 40);
    fs::remove(dir + "/checkpoint.prev.bin");
    try {
        io::load_checkpoint(dir, key, fresh->world, loop);
        ADD_FAILURE() << "a torn checkpoint loaded";
    } catch (const model::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no checkpoint in " + dir + " loads"), std::string::npos) << e.what();
    }
}

}  // namespace
