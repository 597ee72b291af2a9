// contact_census_test.cpp: the contact number Z and the sliding fraction of the time series
// count what physics.md 5 defines. After 20 predictor-corrector steps from
// conf_N500_contacts.txt at rate 0.05 with friction (mu = 1), every pair is classified again
// from its own gap and spring: a contact is h = r / abar - 2 <= 0 (5.1), and a sliding one has
// its tangential spring force at the Coulomb limit kt abar |xi| = mu kn abar^2 (-h) (5.2) while
// a sticking one is below it. The stress system's counts and the sample's Z = 2 C / N and
// sliding fraction S / C must be these.
#include "engine/io/run_output.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <iostream>

namespace {

void expect_census(model::FlowType flow)
{
    const auto config = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    const io::Scene scene = test_support::reference_scene(flow, 0.05);
    auto sim = test_support::make_simulation(scene, config);
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;
    for (int k = 0; k < 20; ++k) sim->program->step(w);
    sim->program->evaluate(w);

    const double kn = io::resolved_kn(scene), kt = io::resolved_kt(scene), mu = scene.physics.mu_dynamic;
    ASSERT_EQ(scene.physics.mu_static, mu);   // one Coulomb limit for sticking and sliding
    const auto& pairs = w.pairs;
    int contacts = 0, sliding = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const double abar = 0.5 * (w.particles.radius[pairs.i[p]] + w.particles.radius[pairs.j[p]]);
        const double h = pairs.distance[p] / abar - 2.0;
        if (h > 0) {
            EXPECT_FALSE(pairs.contact[p]) << "pair " << p << " at gap " << h;
            EXPECT_FALSE(pairs.sliding[p]) << "pair " << p;
            continue;
        }
        EXPECT_TRUE(pairs.contact[p]) << "pair " << p << " at gap " << h;
        ++contacts;
        const double fn = kn * abar * abar * (-h);
        const double ft = kt * abar * pairs.xi.col(static_cast<Eigen::Index>(p)).norm();
        if (pairs.sliding[p]) {
            ++sliding;
            EXPECT_NEAR(ft, mu * fn, 1e-9 * mu * fn) << "a sliding spring sits at the Coulomb limit";
        } else {
            EXPECT_LE(ft, mu * fn * (1 + 1e-12)) << "a sticking spring is within the Coulomb limit";
        }
    }
    // The run has both kinds, so the counts can tell them apart.
    std::cout << "contacts " << contacts << ", sliding " << sliding << '\n';
    EXPECT_GT(sliding, 2);
    EXPECT_GT(contacts - sliding, 10);
    EXPECT_EQ(w.stress.contacts, contacts);
    EXPECT_EQ(w.stress.sliding, sliding);

    const auto sample = io::make_sample(w, scene, 0.0);   // dt only labels the sample
    const double n = static_cast<double>(w.particles.size());
    EXPECT_DOUBLE_EQ(sample.contacts_per_particle, 2.0 * contacts / n);
    EXPECT_DOUBLE_EQ(sample.sliding_fraction, static_cast<double>(sliding) / contacts);
}

TEST(ContactCensus, ShearZAndSlidingFractionCountGapsAndSpringsAtTheCoulombLimit)
{
    expect_census(model::FlowType::shear);
}

TEST(ContactCensus, ExtensionZAndSlidingFractionCountGapsAndSpringsAtTheCoulombLimit)
{
    expect_census(model::FlowType::extension);
}

}  // namespace
