// solve_partial_assembly_test.cpp: a re-solve of the stick-slip iteration assembles only the
// contacts its pass touched (ContactTrial::partial) and copies only their entries into the
// mat-vec's blocks; the matrix, the right-hand sides and the solution must be those of a full
// assembly of the same loads, bit for bit.  From 30 frictional steps with implicit springs
// (conf_N500_contacts.txt, rate 0.05, shear), a third of the contacts' loads and stiffnesses
// are changed as a pass would change them.
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace {

template <class V>
bool same_bits(const V& a, const V& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(*a.data()) * static_cast<std::size_t>(a.size())) == 0;
}

}  // namespace

TEST(SolvePartialAssembly, AReSolveOfTheTouchedContactsEqualsAFullAssemblyBitForBit)
{
    systems::set_blas_threads(1);
    const auto config = io::read_configuration(test_support::reference_path("conf_N500_contacts.txt"));
    auto scene = test_support::reference_scene(model::FlowType::shear, 0.05);
    scene.numerics.contact_integrator = model::ContactIntegrator::implicit_springs;
    auto sim = test_support::make_simulation(scene, config);
    components::World& w = sim->world;
    w.integrator.next_stop = 1e300;
    for (int k = 0; k < 30; ++k) sim->program->step(w);
    ASSERT_GT(w.integrator.dt_pending, 0.0);

    systems::SolveOptions options;
    options.implicit_springs = true;
    options.solver = model::Solver::incomplete_cholesky;
    options.tolerance = 1e-10;
    systems::Solve partial(options);
    partial.solve(w, systems::Columns::total, 0);   // the stage's first solve: a full assembly

    // A pass: every third contact takes a new spring load and stiffness, the rest stand.
    auto& trial = w.contact_trial;
    auto& inter = w.interactions;
    trial.active = true;
    trial.touched.assign(w.pairs.size(), 0);
    int touched = 0, contacts = 0;
    for (std::size_t p = 0; p < w.pairs.size(); ++p) {
        if (!w.pairs.contact[p] || contacts++ % 3) continue;
        trial.touched[p] = 1;
        ++touched;
        const auto c = static_cast<Eigen::Index>(p);
        inter.stiffness_tangential[p] *= 0.5;
        inter.load_contact.col(c) *= 1.1;
        inter.stiffness_load.col(c) *= 0.9;
    }
    ASSERT_GT(touched, 20);
    components::World fresh = w;   // the same loads, to be assembled whole
    fresh.contact_trial.partial = false;
    trial.partial = true;
    partial.solve(w, systems::Columns::total, 0);

    systems::Solve full(options);
    full.solve(fresh, systems::Columns::total, 0);
    EXPECT_TRUE(same_bits(w.linear.values, fresh.linear.values)) << "the matrix";
    EXPECT_TRUE(same_bits(w.linear.rhs, fresh.linear.rhs)) << "the right-hand sides";
    EXPECT_TRUE(same_bits(w.linear.solution, fresh.linear.solution)) << "the solution (the mat-vec's blocks)";
    EXPECT_GT(w.linear.last_iterations, 0);
}
