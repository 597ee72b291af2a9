// determinism_test.cpp: the whole step program gives bitwise identical results on 1 and 2 TBB
// threads (style.md 5): 50 adaptive predictor-corrector steps from conf_N500_contacts.txt at
// rate 0.05 with friction, in simple shear and in planar extension, with implicit and with
// explicit springs (physics.md 8.5), with the stick-slip iteration, with rolling and twisting
// resistance, and under the bounded law with cohesion; positions, velocities, springs, contact states, clock, cell
// and the stress split compared bit for bit.
// BLAS is limited to one thread as in the apps (TBB owns the cores).
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace {

using model::FlowType;

struct Outcome {
    Eigen::Matrix3Xd position, velocity, omega, xi, roll;
    std::vector<double> twist;
    std::vector<std::int32_t> i, j;
    std::vector<std::uint8_t> contact, sliding;
    Eigen::Matrix3d hydrodynamic, contact_stress, repulsive;
    double time = 0, shift = 0, eps = 0;
    std::uint64_t rebuilds = 0;
    int contacts = 0;
};

// Steps per run: a thread-dependent rounding shows in the bits at the first step it occurs;
// 50 steps (contacts created and destroyed, springs advanced, both solves) at ~0.05 s per
// N = 500 step keep the two runs per flow within a few seconds.
constexpr int steps = 50;

Outcome run(FlowType flow, int threads, model::ContactIntegrator springs, int stick_slip_iterations, double mu_rolling,
            bool bounded_cohesive)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    const auto config = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    auto scene = test_support::reference_scene(flow, 0.05);
    scene.numerics.contact_integrator = springs;
    scene.numerics.stick_slip_iterations = stick_slip_iterations;
    scene.physics.mu_rolling = scene.physics.mu_twisting = mu_rolling;
    if (bounded_cohesive) {   // physics.md 5.6, 5.7: a cap on the tangential force, and cohesion
        scene.physics.friction = model::FrictionLaw::bounded;
        scene.physics.max_tangential_force = 0.5;
        scene.physics.cohesion = 0.5;
    }
    auto sim = test_support::make_simulation(scene, config);
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;
    for (int k = 0; k < steps; ++k) sim->program->step(w);
    sim->program->evaluate(w);
    Outcome o;
    o.position = w.particles.position;
    o.velocity = w.particles.velocity_na;
    o.omega = w.particles.omega_na;
    o.xi = w.pairs.xi;
    o.i = w.pairs.i;
    o.j = w.pairs.j;
    o.contact = w.pairs.contact;
    o.sliding = w.pairs.sliding;
    o.hydrodynamic = w.stress.hydrodynamic;
    o.contact_stress = w.stress.contact;
    o.repulsive = w.stress.repulsive;
    o.time = w.clock.time;
    o.shift = w.cell.shift;
    o.eps = w.cell.eps_since_remap;
    o.rebuilds = w.neighbours.rebuilds;
    o.contacts = w.stress.contacts;
    o.roll = w.rolling.roll;
    o.twist = w.rolling.twist;
    return o;
}

template <class M>
bool same_bits(const M& a, const M& b)
{
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check(FlowType flow, model::ContactIntegrator springs = model::ContactIntegrator::explicit_springs,
           int stick_slip_iterations = 0, double mu_rolling = 0, bool bounded_cohesive = false)
{
    systems::set_blas_threads(1);
    const Outcome one = run(flow, 1, springs, stick_slip_iterations, mu_rolling, bounded_cohesive);
    const Outcome two = run(flow, 2, springs, stick_slip_iterations, mu_rolling, bounded_cohesive);
    EXPECT_TRUE(same_bits(one.roll, two.roll));
    EXPECT_EQ(one.twist, two.twist);
    if (mu_rolling > 0) EXPECT_GT(one.roll.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(same_bits(one.position, two.position));
    EXPECT_TRUE(same_bits(one.velocity, two.velocity));
    EXPECT_TRUE(same_bits(one.omega, two.omega));
    EXPECT_TRUE(same_bits(one.xi, two.xi));
    EXPECT_EQ(one.i, two.i);
    EXPECT_EQ(one.j, two.j);
    EXPECT_EQ(one.contact, two.contact);
    EXPECT_EQ(one.sliding, two.sliding);
    EXPECT_TRUE(same_bits(one.hydrodynamic, two.hydrodynamic));
    EXPECT_TRUE(same_bits(one.contact_stress, two.contact_stress));
    EXPECT_TRUE(same_bits(one.repulsive, two.repulsive));
    EXPECT_TRUE(same_bits(one.time, two.time));
    EXPECT_TRUE(same_bits(one.shift, two.shift));
    EXPECT_TRUE(same_bits(one.eps, two.eps));
    EXPECT_EQ(one.rebuilds, two.rebuilds);
    // The run does something: contacts with springs, time advanced.
    EXPECT_GT(one.contacts, 50);
    EXPECT_GT(one.xi.cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(one.time, 0.0);
}

}  // namespace

TEST(Determinism, FiftyFrictionalStepsAreBitwiseIdenticalOnOneAndTwoThreadsInShear)
{
    check(FlowType::shear);
}

TEST(Determinism, FiftyFrictionalStepsAreBitwiseIdenticalOnOneAndTwoThreadsInExtension)
{
    check(FlowType::extension);
}

TEST(Determinism, FiftyFrictionalStepsWithImplicitSpringsAreBitwiseIdenticalOnOneAndTwoThreadsInShear)
{
    check(FlowType::shear, model::ContactIntegrator::implicit_springs);
}

TEST(Determinism, FiftyFrictionalStepsWithImplicitSpringsAreBitwiseIdenticalOnOneAndTwoThreadsInExtension)
{
    check(FlowType::extension, model::ContactIntegrator::implicit_springs);
}

TEST(Determinism, FiftyFrictionalStepsWithTheStickSlipIterationAreBitwiseIdenticalOnOneAndTwoThreadsInShear)
{
    check(FlowType::shear, model::ContactIntegrator::implicit_springs, 5);
}

TEST(Determinism, FiftyFrictionalStepsWithTheStickSlipIterationAreBitwiseIdenticalOnOneAndTwoThreadsInExtension)
{
    check(FlowType::extension, model::ContactIntegrator::implicit_springs, 5);
}

// Rolling and twisting resistance (physics.md 5.8) with the stick-slip iteration.
TEST(Determinism, FiftyStepsWithRollingAndTwistingResistanceAreBitwiseIdenticalOnOneAndTwoThreadsInShear)
{
    check(FlowType::shear, model::ContactIntegrator::implicit_springs, 5, 0.1);
}

TEST(Determinism, FiftyStepsWithRollingAndTwistingResistanceAreBitwiseIdenticalOnOneAndTwoThreadsInExtension)
{
    check(FlowType::extension, model::ContactIntegrator::implicit_springs, 5, 0.1);
}


// The bounded tangential law with cohesion (physics.md 5.6, 5.7) with the stick-slip iteration.
TEST(Determinism, FiftyStepsUnderTheBoundedLawWithCohesionAreBitwiseIdenticalOnOneAndTwoThreadsInShear)
{
    check(FlowType::shear, model::ContactIntegrator::implicit_springs, 5, 0, true);
}

TEST(Determinism, FiftyStepsUnderTheBoundedLawWithCohesionAreBitwiseIdenticalOnOneAndTwoThreadsInExtension)
{
    check(FlowType::extension, model::ContactIntegrator::implicit_springs, 5, 0, true);
}
