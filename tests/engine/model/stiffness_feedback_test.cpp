// stiffness_feedback_test.cpp: the feedback of physics.md 8.6 (engine/model/stiffness.cpp)
// against hand-computed updates, its clamps and range, and its convergence on a contact whose
// overlap is force / kn: the error of ln kn halves every window.
#include "engine/io/scene.hpp"
#include "engine/model/stiffness.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using components::ContactStiffness;
using model::StiffnessFeedback;

StiffnessFeedback feedback_of_defaults()
{
    io::Scene scene;   // kn, kt "auto", auto_stiffness = "feedback"
    return io::stiffness_feedback(scene);
}

ContactStiffness start(double kn, double kt)
{
    ContactStiffness s;
    s.kn = kn;
    s.kt = kt;
    return s;
}

TEST(StiffnessFeedback, TheDefaultSceneMovesBothStiffnessesToTheTargets)
{
    const StiffnessFeedback f = feedback_of_defaults();
    EXPECT_TRUE(f.kn_on);
    EXPECT_TRUE(f.kt_on);
    EXPECT_DOUBLE_EQ(f.overlap_target, 0.003);
    EXPECT_DOUBLE_EQ(f.stretch_target, 0.0025);
    EXPECT_DOUBLE_EQ(f.window, 0.1);
    io::Scene scene;
    scene.rate = 0.05;
    const ContactStiffness s = io::initial_stiffness(scene);
    EXPECT_DOUBLE_EQ(s.kn, 1e4 * std::pow(2.5, 2.5));   // the rate rule is where it starts
    EXPECT_DOUBLE_EQ(s.kt, 0.5 * s.kn);
}

TEST(StiffnessFeedback, FixedNumbersTheRateRuleOrNoContactsSwitchItOff)
{
    io::Scene fixed_kn;
    fixed_kn.physics.kn = 2e4;
    EXPECT_FALSE(io::stiffness_feedback(fixed_kn).active());
    io::Scene rule;
    rule.physics.auto_stiffness = model::AutoStiffness::rate;
    EXPECT_FALSE(io::stiffness_feedback(rule).active());
    io::Scene no_contacts;
    no_contacts.physics.contacts = false;
    EXPECT_FALSE(io::stiffness_feedback(no_contacts).active());
    io::Scene fixed_kt;
    fixed_kt.physics.kt = 3e3;
    EXPECT_TRUE(io::stiffness_feedback(fixed_kt).kn_on);
    EXPECT_FALSE(io::stiffness_feedback(fixed_kt).kt_on);
    io::Scene frictionless;
    frictionless.physics.mu_static = frictionless.physics.mu_dynamic = 0;
    EXPECT_FALSE(io::stiffness_feedback(frictionless).kt_on);

    ContactStiffness s = start(2e4, 1e4);
    EXPECT_FALSE(io::stiffness_feedback(fixed_kn).take(s, 0.5, 0.05, 0.05));
    EXPECT_EQ(s.kn, 2e4);
    EXPECT_EQ(s.largest_overlap, 0) << "an inactive feedback keeps no window";
}

// Window of 0.1 with outputs every 0.02: the largest overlap and stretch of the five states
// decide, at the state that completes the window; kn *= sqrt(0.0048 / 0.003), kt *= sqrt(0.0009 / 0.0025).
TEST(StiffnessFeedback, AWindowMovesKnAndKtByTheRootOfTheirRatiosToTheTargets)
{
    const StiffnessFeedback f = feedback_of_defaults();
    ContactStiffness s = start(1e5, 5e4);
    const double overlaps[] = {0.001, 0.0048, 0.002, 0.0031, 0.0007};
    const double stretches[] = {0.0001, 0.0002, 0.0009, 0.0003, 0.0001};
    for (int k = 0; k < 4; ++k) {
        EXPECT_FALSE(f.take(s, 0.02 * (k + 1), overlaps[k], stretches[k]));
        EXPECT_EQ(s.kn, 1e5);
    }
    EXPECT_DOUBLE_EQ(s.largest_overlap, 0.0048);
    EXPECT_TRUE(f.take(s, 0.1, overlaps[4], stretches[4]));
    EXPECT_NEAR(s.kn, 1e5 * std::sqrt(1.6), 1e-9);
    EXPECT_NEAR(s.kt, 5e4 * 0.6, 1e-9);
    EXPECT_EQ(s.adjustments, 1u);
    EXPECT_DOUBLE_EQ(s.window_start, 0.1);
    EXPECT_EQ(s.largest_overlap, 0) << "the next window starts empty";
    EXPECT_FALSE(f.take(s, 0.12, 0.1, 0.1)) << "the next window ends at 0.2";
}

TEST(StiffnessFeedback, EachMoveIsClampedToAFactorOfTwoAndKnToItsRange)
{
    const StiffnessFeedback f = feedback_of_defaults();
    ContactStiffness s = start(1e5, 5e4);
    EXPECT_TRUE(f.take(s, 0.1, 0.3, 1e-6));   // ratios 100 and 4e-4
    EXPECT_DOUBLE_EQ(s.kn, 2e5);
    EXPECT_DOUBLE_EQ(s.kt, 2.5e4);

    ContactStiffness high = start(8e6, 4e6);
    EXPECT_TRUE(f.take(high, 0.1, 0.03, 0.025));
    EXPECT_DOUBLE_EQ(high.kn, model::feedback_kn_max);
    EXPECT_DOUBLE_EQ(high.kt, 0.5 * model::feedback_kn_max);
    ContactStiffness low = start(1.5e4, 7e3);
    EXPECT_TRUE(f.take(low, 0.1, 1e-5, 1e-5));
    EXPECT_DOUBLE_EQ(low.kn, model::feedback_kn_min);
    EXPECT_DOUBLE_EQ(low.kt, 0.5 * model::feedback_kn_min);
    ContactStiffness floor = start(model::feedback_kn_min, 0.5 * model::feedback_kn_min);
    EXPECT_FALSE(f.take(floor, 0.1, 1e-5, 1e-5)) << "held at the range's end: nothing moved";
    EXPECT_EQ(floor.adjustments, 0u);
}

TEST(StiffnessFeedback, AWindowWithoutContactsChangesNothing)
{
    const StiffnessFeedback f = feedback_of_defaults();
    ContactStiffness s = start(1e5, 5e4);
    for (int k = 1; k <= 5; ++k) EXPECT_FALSE(f.take(s, 0.02 * k, 0.0, 0.0));
    EXPECT_EQ(s.kn, 1e5);
    EXPECT_EQ(s.kt, 5e4);
    EXPECT_DOUBLE_EQ(s.window_start, 0.1) << "the empty window still closes";
}

// A contact pressed by a fixed force: overlap = F / kn, stretch = T / kt.  The stiffnesses that meet
// the targets are F / overlap_target and T / stretch_target; ln kn - ln kn* halves every window.
TEST(StiffnessFeedback, OnAForceOverStiffnessContactTheLogErrorHalvesEachWindow)
{
    const StiffnessFeedback f = feedback_of_defaults();
    const double force = 900.0, tangential = 200.0;
    const double kn_star = force / f.overlap_target, kt_star = tangential / f.stretch_target;
    ContactStiffness s = start(1.2e5, 1.2e5);   // ln errors 0.916 (low) and 0.405 (high)
    double err_n = std::log(s.kn / kn_star), err_t = std::log(s.kt / kt_star);
    for (int w = 1; w <= 12; ++w) {
        const bool moved = f.take(s, 0.1 * w, force / s.kn, tangential / s.kt);
        EXPECT_TRUE(moved);
        const double now_n = std::log(s.kn / kn_star), now_t = std::log(s.kt / kt_star);
        EXPECT_NEAR(now_n, 0.5 * err_n, 1e-9) << "window " << w;
        EXPECT_NEAR(now_t, 0.5 * err_t, 1e-9) << "window " << w;
        err_n = now_n;
        err_t = now_t;
    }
    EXPECT_NEAR(s.kn / kn_star, 1.0, 1e-3);
    EXPECT_NEAR(force / s.kn, f.overlap_target, 1e-5);
}

}  // namespace
