// lubrication_cutoff_test.cpp: physics.lub_cutoff (physics.md 4.2).
// - sharp: the gap functions 1/(h + delta) and ln(1/(h + delta)) up to h_max, 0 beyond (a jump);
// - continuous: both shifted by their value at h_max, so they vanish there, and the dashpot that
//   continues the lubrication (t_c <= 0) shifted the same way, so they meet at contact;
// - "auto" resolves to continuous with Brownian forces and to sharp without.
#include "engine/io/scene.hpp"
#include "engine/model/resistance_functions.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

struct Pair {
    double zeta, ell, h;   // h: the gap as the pair list computed it
};

// The pair's zeta and ell at reduced gap h for two unit spheres.
Pair gap_functions(std::optional<model::LubricationCutoff> cutoff, double h, bool brownian = false)
{
    io::Scene s = test_support::reference_scene(model::FlowType::shear, 0.02);
    s.physics.lub_cutoff = cutoff;
    s.physics.contact_relaxation_time = 0;
    if (brownian) {
        s.physics.brownian = true;
        s.numerics.fixed_dt = 1e-4;
    }
    auto sim = test_support::make_simulation(s, test_support::two_spheres({10, 10, 10}, 1, {12 + h, 10, 10}, 1));
    const auto& in = sim->world.interactions;
    EXPECT_EQ(in.zeta.size(), 1u);
    return {in.zeta[0], in.ell[0], sim->world.pairs.gap[0]};
}

constexpr double delta = 1e-3, h_max = 0.5;

}  // namespace

TEST(LubricationCutoff, SharpKeepsTheGapFunctionsUpToHMaxAndJumpsToZero)
{
    for (const double h : {0.01, 0.3, h_max - 1e-9}) {
        const Pair p = gap_functions(model::LubricationCutoff::sharp, h);
        EXPECT_EQ(p.zeta, model::resistance::gap_zeta(p.h, delta)) << h;
        EXPECT_EQ(p.ell, model::resistance::gap_ell(p.h, delta)) << h;
    }
    const Pair beyond = gap_functions(model::LubricationCutoff::sharp, h_max + 1e-9);
    EXPECT_EQ(beyond.zeta, 0.0);
    EXPECT_EQ(beyond.ell, 0.0);
}

TEST(LubricationCutoff, ContinuousVanishesAtHMaxAndMeetsTheDashpotAtContact)
{
    const auto shifted = [](double h) {
        return std::pair{1 / (h + delta) - 1 / (h_max + delta), std::log((h_max + delta) / (h + delta))};
    };
    for (const double h : {0.01, 0.3}) {
        const Pair p = gap_functions(model::LubricationCutoff::continuous, h);
        EXPECT_NEAR(p.zeta, shifted(p.h).first, 1e-12 * p.zeta) << h;
        EXPECT_NEAR(p.ell, shifted(p.h).second, 1e-12 * p.ell) << h;
    }
    const Pair edge = gap_functions(model::LubricationCutoff::continuous, h_max - 1e-9);
    EXPECT_LT(edge.zeta, 1e-8);
    EXPECT_LT(edge.ell, 1e-8);
    // Just inside contact the dashpot holds what the lubrication tends to at h -> 0.
    const Pair contact = gap_functions(model::LubricationCutoff::continuous, -1e-6);
    EXPECT_NEAR(contact.zeta, shifted(0).first, 1e-9 * contact.zeta);
    EXPECT_NEAR(contact.ell, shifted(0).second, 1e-12 * contact.ell);
    const Pair near = gap_functions(model::LubricationCutoff::continuous, 1e-9);
    EXPECT_NEAR(near.zeta / contact.zeta, 1.0, 1e-5);
    EXPECT_NEAR(near.ell / contact.ell, 1.0, 1e-5);
}

TEST(LubricationCutoff, AutoIsContinuousWithBrownianForcesAndSharpWithout)
{
    EXPECT_EQ(gap_functions(std::nullopt, 0.3).zeta, gap_functions(model::LubricationCutoff::sharp, 0.3).zeta);
    EXPECT_EQ(gap_functions(std::nullopt, 0.3, true).zeta, gap_functions(model::LubricationCutoff::continuous, 0.3).zeta);
    EXPECT_NE(gap_functions(model::LubricationCutoff::sharp, 0.3).zeta,
              gap_functions(model::LubricationCutoff::continuous, 0.3).zeta);
}
