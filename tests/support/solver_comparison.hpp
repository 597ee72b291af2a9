// solver_comparison.hpp: helpers that compare an iterative solve path with the direct one:
// the direct velocities of a world's current matrix, and two runs of the same steps.
#pragma once

#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include "tests/support/report.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>

#include <functional>
#include <memory>
#include <string>

namespace test_support {

// The frictional N = 500 configuration the solver tests step from (read once).
inline const io::Configuration& contacts_configuration()
{
    static const auto config = io::read_configuration(reference_path("conf_N500_contacts.txt"));
    return config;
}

// The reference scene at rate 0.05 solved by `solver` to `tolerance`, with small fixed steps
// (an older factor stays a good preconditioner).
inline io::Scene solver_scene(model::FlowType flow, model::Solver solver, double tolerance)
{
    auto scene = reference_scene(flow, 0.05);
    scene.numerics.solver = solver;
    scene.numerics.solver_tolerance = tolerance;
    scene.numerics.fixed_dt = 1e-5;
    return scene;
}

// Runs `steps` adaptive steps of `scene` from the contacts configuration on 1 and on 2 threads and
// expects the positions and the stress to be bitwise the same.
inline void expect_bitwise_on_one_and_two_threads(io::Scene scene, int steps)
{
    systems::set_blas_threads(1);
    scene.numerics.fixed_dt.reset();   // the adaptive step: a rounding would show in dt too
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        auto sim = make_simulation(scene, contacts_configuration());
        sim->world.integrator.next_stop = 1e300;
        for (int k = 0; k < steps; ++k) sim->program->step(sim->world);
        sim->program->evaluate(sim->world);
        return std::make_pair(Eigen::Matrix3Xd(sim->world.particles.position), Eigen::Matrix3d(sim->world.stress.total()));
    };
    const auto one = run(1), two = run(2);
    EXPECT_EQ(std::memcmp(one.first.data(), two.first.data(), sizeof(double) * static_cast<std::size_t>(one.first.size())), 0);
    EXPECT_EQ(std::memcmp(one.second.data(), two.second.data(), sizeof(double) * 9), 0);
}

// The velocities of a direct solve (fresh factor) of the world's current matrix.
inline Eigen::Matrix3Xd direct_velocities(const components::World& world)
{
    components::World copy = world;
    systems::SolveOptions options;
    options.rotations = world.linear.dofs_per_particle == 6;
    options.solver = model::Solver::direct;
    systems::Solve direct(options);
    direct(copy);
    return copy.particles.velocity_na;
}

struct TrajectoryDifference {
    std::unique_ptr<Simulation> iterative;   // the run with the scene's own solver
    double position = 0;                     // max |x - x_direct| after the steps (a)
    double stress = 0;                       // relative difference of the total stress
};

// `steps` steps with the scene's solver and with the direct one from the same start.
inline TrajectoryDifference against_direct(const io::Scene& scene, const io::Configuration& config, int steps)
{
    auto direct_scene = scene;
    direct_scene.numerics.solver = model::Solver::direct;
    TrajectoryDifference out;
    out.iterative = make_simulation(scene, config);
    auto direct = make_simulation(direct_scene, config);
    for (auto* s : {out.iterative.get(), direct.get()}) {
        s->world.integrator.next_stop = 1e300;
        for (int k = 0; k < steps; ++k) s->program->step(s->world);
        s->program->evaluate(s->world);
    }
    const auto& a = out.iterative->world;
    const auto& b = direct->world;
    out.position = (a.particles.position - b.particles.position).cwiseAbs().maxCoeff();
    out.stress = (a.stress.total() - b.stress.total()).norm() / b.stress.total().norm();
    return out;
}

// The tolerance knob of an iterative path: for tolerances 1e-4, 1e-7, 1e-10 and 1e-13, `solved`
// gives a world just solved at that tolerance; the residual must meet it, the iterations must
// not fall and the error against the direct solve must fall, to 1e-10 at the tightest.
// Returns "tolerance:iterations/error ..." for the test report.
inline std::string check_tolerance_sweep(const std::function<std::unique_ptr<Simulation>(double)>& solved)
{
    int previous_iterations = -1;
    double previous_error = 1e300;
    std::string record;
    for (const double tol : {1e-4, 1e-7, 1e-10, 1e-13}) {
        SCOPED_TRACE("tolerance " + sci(tol));
        const auto sim = solved(tol);
        const auto& w = sim->world;
        const auto& lin = w.linear;
        EXPECT_EQ(lin.pcg_fallbacks, 0u);
        EXPECT_LE(lin.last_residual, tol);
        EXPECT_GE(lin.last_iterations, previous_iterations);
        const Eigen::Matrix3Xd direct = direct_velocities(w);
        const double err = (w.particles.velocity_na - direct).norm() / direct.norm();
        EXPECT_LT(err, previous_error) << lin.last_iterations << " iterations";
        previous_iterations = lin.last_iterations;
        previous_error = err;
        record += sci(tol) + ":" + std::to_string(lin.last_iterations) + "/" + sci(err) + " ";
    }
    EXPECT_LE(previous_error, 1e-10);
    return record;
}

// Both flows: 40 frictional steps with the scene's solver follow the direct path to 1e-10 a in
// position and 1e-8 in stress; `check` looks at the iterative run's world (its counters).
// Returns "flow: position stress ..." for the test report.
inline std::string check_follows_direct(const std::function<io::Scene(model::FlowType)>& scene_of,
                                        const io::Configuration& config,
                                        const std::function<void(const components::World&)>& check)
{
    std::string record;
    for (const model::FlowType flow : {model::FlowType::shear, model::FlowType::extension}) {
        SCOPED_TRACE(flow_name(flow));
        const auto d = against_direct(scene_of(flow), config, 40);
        check(d.iterative->world);
        EXPECT_LE(d.position, 1e-10);
        EXPECT_LE(d.stress, 1e-8);
        record += std::string(flow_name(flow)) + ": " + sci(d.position) + " " + sci(d.stress) + " ";
    }
    return record;
}

}  // namespace test_support
