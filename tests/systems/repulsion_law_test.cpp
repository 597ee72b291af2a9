// repulsion_law_test.cpp: the repulsive force law of physics.md 6 and check 13.14:
// Derjaguin prefactor, value at g = lambda, plateau in overlap, force = -dU/dr, the `unit`
// prefactor of section 15.1, and F_R(0)/2 for two reference spheres at contact.
#include "systems/repulsion.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace {

using model::RepulsionPrefactor;
using model::RepulsionLaw;

const std::vector<std::array<double, 2>> radii = {{1.0, 1.0}, {1.0, 1.4}, {1.2, 1.0}, {1.4, 1.4}, {1.0, 2.5}};

double reduced_radius(double ai, double aj) { return ai * aj / (ai + aj); }

TEST(RepulsionLaw, AtOneScreeningLengthIsTheContactValueTimesOneOverE)
{
    for (double lambda : {0.02, 0.05}) {
        const RepulsionLaw law{3.5, lambda, RepulsionPrefactor::derjaguin};
        for (const auto& r : radii)
            EXPECT_NEAR(law.force(r[0], r[1], lambda), 3.5 * reduced_radius(r[0], r[1]) * std::exp(-1.0), 1e-14)
                << "radii " << r[0] << ", " << r[1];
    }
}

TEST(RepulsionLaw, DecaysExponentiallyWithTheSurfaceGap)
{
    const RepulsionLaw law{2.0, 0.02, RepulsionPrefactor::derjaguin};
    for (const auto& r : radii)
        for (double g : {1e-6, 0.003, 0.01, 0.1, 0.5})
            EXPECT_NEAR(law.force(r[0], r[1], g), 2.0 * reduced_radius(r[0], r[1]) * std::exp(-g / 0.02),
                        1e-14 * 2.0);
}

TEST(RepulsionLaw, IsHeldAtItsContactValueInOverlap)
{
    const RepulsionLaw law{50.0, 0.02, RepulsionPrefactor::derjaguin};
    for (const auto& r : radii) {
        const double contact = 50.0 * reduced_radius(r[0], r[1]);
        for (double g : {0.0, -1e-9, -0.01, -0.05, -0.3}) EXPECT_DOUBLE_EQ(law.force(r[0], r[1], g), contact) << g;
        // continuous at contact
        EXPECT_NEAR(law.force(r[0], r[1], 1e-12), contact, 1e-8);
    }
}

TEST(RepulsionLaw, TwoReferenceSpheresAtContactRepelWithHalfTheForceScale)
{
    const RepulsionLaw law{1.0, 0.02, RepulsionPrefactor::derjaguin};
    EXPECT_DOUBLE_EQ(law.force(1.0, 1.0, 0.0), 0.5);
    const RepulsionLaw default_law;
    EXPECT_DOUBLE_EQ(default_law.force(1.0, 1.0, 0.0), default_law.scale / 2);
    EXPECT_EQ(default_law.length, 0.02);
    EXPECT_EQ(default_law.prefactor, RepulsionPrefactor::derjaguin);
}

TEST(RepulsionLaw, UnitPrefactorGivesTheLiteralExponential)
{
    const RepulsionLaw law{4.0, 0.02, RepulsionPrefactor::unit};
    for (const auto& r : radii) {
        EXPECT_DOUBLE_EQ(law.force(r[0], r[1], 0.0), 4.0);
        EXPECT_DOUBLE_EQ(law.force(r[0], r[1], -0.02), 4.0);
        for (double g : {0.001, 0.02, 0.1}) EXPECT_NEAR(law.force(r[0], r[1], g), 4.0 * std::exp(-g / 0.02), 1e-14);
    }
}

TEST(RepulsionLaw, ForceIsMinusTheDerivativeOfThePotential)
{
    // r = ai + aj + g, so dU/dr = dU/dg; central differences of the potential.
    for (auto prefactor : {RepulsionPrefactor::derjaguin, RepulsionPrefactor::unit}) {
        const RepulsionLaw law{7.0, 0.02, prefactor};
        for (const auto& r : radii) {
            for (double g : {-0.05, -0.01, 0.002, 0.01, 0.02, 0.05, 0.1, 0.3}) {
                const double step = 1e-6;
                const double derivative =
                    (law.potential(r[0], r[1], g + step) - law.potential(r[0], r[1], g - step)) / (2 * step);
                const double f = law.force(r[0], r[1], g);
                EXPECT_NEAR(-derivative, f, 1e-6 * f) << "radii " << r[0] << ", " << r[1] << " g " << g;
            }
            // the potential decreases to zero far away and is continuous at contact
            EXPECT_LT(law.potential(r[0], r[1], 1.0), 1e-20);
            EXPECT_NEAR(law.potential(r[0], r[1], 1e-12), law.potential(r[0], r[1], -1e-12), 1e-10);
        }
    }
}

}  // namespace
