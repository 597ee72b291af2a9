// stiffness_feedback_run_test.cpp: the feedback of physics.md 8.6 inside a run.  The time series
// is replayed against the rule by hand (each window's largest overlap and stretch give the next
// kn, kt), and an adjustment gives the forces that a program built with the new stiffnesses
// gives for the same state.
#include "engine/simulation/run.hpp"
#include "engine/simulation/world_setup.hpp"
#include "engine/simulation/program.hpp"
#include "tests/support/run_folder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

using test_support::Row;
using test_support::read_series;

double moved(double k, double measured, double target, double lo, double hi)
{
    if (measured <= 0) return k;
    return std::min(hi, std::max(lo, k * std::min(2.0, std::max(0.5, std::sqrt(measured / target)))));
}

// Shear or extension at rate 0.05 (thickened), N = 100, window 0.05: the rows written between the
// first and the last are the output states the feedback takes.
void expect_feedback_replayed(model::FlowType flow, const std::string& name)
{
    io::Scene scene = test_support::small_run_scene(flow, 0.05, 0.5, name);
    scene.physics.stiffness_window = 0.05;
    auto r = test_support::setup_run(scene);
    std::ostringstream log;
    simulation::run(scene, r->world, *r->program, log);
    const auto rows = read_series(scene.output.dir + "/timeseries.tsv");
    ASSERT_GT(rows.size(), 10u);
    const double target_n = scene.physics.overlap_target, target_t = scene.physics.stretch_target;
    double start = 0, overlap = 0, stretch = 0, kn = rows[0].at("kn"), kt = rows[0].at("kt");
    EXPECT_NEAR(kn / model::auto_kn(0.05), 1.0, 1e-9);   // the time series prints 10 digits
    int moves = 0;
    for (std::size_t k = 1; k + 1 < rows.size(); ++k) {
        const Row& row = rows[k];
        EXPECT_NEAR(row.at("kn") / kn, 1.0, 1e-8) << "row " << k;
        EXPECT_NEAR(row.at("kt") / kt, 1.0, 1e-8) << "row " << k;
        overlap = std::max(overlap, row.at("max_overlap"));
        stretch = std::max(stretch, row.at("max_stretch"));
        if (row.at("strain") < start + scene.physics.stiffness_window - 1e-9) continue;
        const double kn_next = moved(kn, overlap, target_n, 1e4, 1e7);
        const double kt_next = moved(kt, stretch, target_t, 5e3, 5e6);
        moves += kn_next != kn || kt_next != kt;
        kn = kn_next;
        kt = kt_next;
        start = row.at("strain");
        overlap = stretch = 0;
    }
    EXPECT_NEAR(rows.back().at("kn") / kn, 1.0, 1e-8);
    EXPECT_GE(moves, 5) << "the run must exercise the feedback";
    EXPECT_EQ(r->world.stiffness.adjustments, static_cast<std::uint64_t>(moves));
    EXPECT_NE(rows.back().at("kn"), rows[0].at("kn"));
    // The contact law took them: the final state's springs are kn abar^2 |h| with the last kn.
    const auto& w = r->world;
    int springs = 0;
    for (std::size_t p = 0; p < w.pairs.size(); ++p) {
        if (!w.pairs.contact[p]) continue;
        const double abar = 0.5 * (w.particles.radius[w.pairs.i[p]] + w.particles.radius[w.pairs.j[p]]);
        EXPECT_NEAR(w.interactions.spring_normal[p], w.stiffness.kn * abar * abar * (-w.pairs.gap[p]),
                    1e-9 * w.interactions.spring_normal[p]) << "pair " << p;
        ++springs;
    }
    EXPECT_GT(springs, 0);
    std::filesystem::remove_all(scene.output.dir);
}

TEST(StiffnessFeedbackRun, ShearTimeSeriesFollowsTheRuleFromItsOwnOverlapsAndStretches)
{
    expect_feedback_replayed(model::FlowType::shear, "feedback_shear");
}

TEST(StiffnessFeedbackRun, ExtensionTimeSeriesFollowsTheRuleFromItsOwnOverlapsAndStretches)
{
    expect_feedback_replayed(model::FlowType::extension, "feedback_extension");
}

// Mid-run, kn and kt are changed to new values: the recomputed pair forces equal those of a
// program built for a scene with those stiffnesses, restored on the same state.
TEST(StiffnessFeedbackRun, AnAdjustmentGivesTheForcesOfAProgramBuiltWithTheNewStiffnesses)
{
    io::Scene scene = test_support::small_run_scene(model::FlowType::shear, 0.05, 0.2, "feedback_forces");
    scene.physics.auto_stiffness = model::AutoStiffness::rate;
    auto r = test_support::setup_run(scene);
    std::ostringstream log;
    simulation::run(scene, r->world, *r->program, log);
    int contacts = 0;
    for (auto c : r->world.pairs.contact) contacts += c;
    ASSERT_GT(contacts, 0);

    const std::vector<double> before = r->world.interactions.spring_normal;
    const double kn_before = r->world.stiffness.kn;
    r->world.stiffness.kn = 3.1e5;
    r->world.stiffness.kt = 0.9e5;
    r->program->stiffness_changed(r->world);

    io::Scene fixed = scene;
    fixed.physics.kn = 3.1e5;
    fixed.physics.kt = 0.9e5;
    components::World copy = r->world;
    auto other = simulation::make_program(fixed, copy);
    copy.stiffness = r->world.stiffness;
    other->restore(copy);
    const auto &a = r->world.interactions, &b = copy.interactions;
    EXPECT_TRUE(a.load_contact == b.load_contact);
    EXPECT_EQ(a.spring_normal, b.spring_normal);
    EXPECT_EQ(a.stiffness_normal, b.stiffness_normal);
    EXPECT_EQ(a.zeta, b.zeta);
    for (std::size_t p = 0; p < a.block_ii.size(); ++p) ASSERT_TRUE(a.block_ii[p] == b.block_ii[p]) << "pair " << p;
    // The spring's normal force kn abar^2 |h| scales with kn: the state did not move.
    int springs = 0;
    for (std::size_t p = 0; p < before.size(); ++p) {
        if (!(before[p] > 0)) continue;
        ++springs;
        EXPECT_NEAR(a.spring_normal[p] / before[p], 3.1e5 / kn_before, 1e-12 * 3.1e5 / kn_before) << "pair " << p;
    }
    EXPECT_GT(springs, 0);
    std::filesystem::remove_all(scene.output.dir);
}

}  // namespace
