// solver_bench.cpp: the pieces of one solve of the 6N x 6N resistance matrix
// at phi = 0.54, rate 0.02, after 20 steps from a contact-free start: numeric factorisation,
// a triangular solve of one right-hand side with that factor, and one symmetric mat-vec,
// for each fill-reducing ordering (0 AMD, 1 METIS = "auto", 2 CHOLMOD's own default choice);
// the symbolic analysis time, the factor's nonzeros and flops, and the block mat-vec and
// block-Jacobi preconditioner of the iterative paths as counters (the inputs and calibration of
// the automatic solver's cost model, solve.hpp).  Args: N, ordering.
#include "bench/bench_support.hpp"
#include "engine/simulation/simulation.hpp"
#include "systems/shared/block_incomplete_cholesky.hpp"
#include "systems/solve.hpp"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <map>
#include <string>

namespace {

model::Ordering ordering_of(long k)
{
    return k == 0 ? model::Ordering::amd : k == 1 ? model::Ordering::metis : model::Ordering::cholmod;
}

// A world 20 steps into a run (pairs, contacts, resistance blocks current).
components::World stepped_world(int n)
{
    io::Scene scene;
    scene.rate = 0.02;
    simulation::Simulation sim(scene, bench_support::packing(n));
    components::World& world = sim.world();
    sim.program().initialise(world);
    world.integrator.next_stop = 1e300;
    for (int k = 0; k < 20; ++k) sim.program().step(world);
    return world;
}

void factorise(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    static std::map<int, components::World> worlds;
    const int n = static_cast<int>(state.range(0));
    if (!worlds.count(n)) worlds.emplace(n, stepped_world(n));
    components::World world = worlds.at(n);
    systems::SolveOptions options;
    options.ordering = ordering_of(state.range(1));
    options.solver = model::Solver::direct;
    systems::Solve solve(options);
    solve(world);   // analysis + first factorisation
    const auto lin0 = world.linear;
    for (auto _ : state) solve(world);
    const double calls = static_cast<double>(state.iterations());
    state.counters["factorise_ms"] = 1e3 * (world.linear.seconds_factorise - lin0.seconds_factorise) / calls;
    state.counters["solve3_ms"] = 1e3 * (world.linear.seconds_solve - lin0.seconds_solve) / calls;
    state.counters["assemble_ms"] = 1e3 * (world.linear.seconds_assemble - lin0.seconds_assemble) / calls;
    state.counters["analyse_ms"] = 1e3 * lin0.seconds_analyse;
    state.counters["factor_Mflop"] = 1e-6 * world.linear.factor_flops;
    state.counters["factor_entries"] = world.linear.factor_entries;
    const auto elapsed_ms = [](auto t0, int calls) {
        return 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / calls;
    };
    const int products = 20;
    const double solve_before = world.linear.seconds_solve;
    for (int k = 0; k < products; ++k) solve.solve(world, false);
    state.counters["solve1_ms"] = 1e3 * (world.linear.seconds_solve - solve_before) / products;

    const Eigen::VectorXd x = Eigen::VectorXd::Random(world.linear.rhs.rows());
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < products; ++k) benchmark::DoNotOptimize(systems::symmetric_multiply(world.linear, x));
    state.counters["matvec_ms"] = elapsed_ms(t0, products);

    systems::SymmetricBlocks blocks;
    systems::DiagonalBlockInverse jacobi;
    blocks.build(world.linear);
    blocks.fill(world.linear);
    jacobi.compute(world.linear);
    state.counters["live_blocks"] = static_cast<double>(blocks.live_blocks());
    const Eigen::MatrixXd xm = x;
    Eigen::MatrixXd y;
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < products; ++k) blocks.multiply(xm, y);
    state.counters["block_matvec_ms"] = elapsed_ms(t0, products);
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < products; ++k) jacobi.apply(xm, y);
    state.counters["jacobi_apply_ms"] = elapsed_ms(t0, products);

    // Whole block-Jacobi iterations (mat-vec, preconditioner and vector work), each solve from a
    // zero start, and the automatic switch's break-even for this matrix.
    auto& lin = world.linear;
    // Five solves from zero starts with `solver`: ms per iteration and iterations per solve.
    const auto iterations = [&](systems::Solve& solver, const std::string& prefix) {
        const auto iterations_before = lin.pcg_iterations;
        const double seconds_before = lin.seconds_pcg + lin.seconds_solve;
        for (int k = 0; k < 5; ++k) {
            lin.warm_total.resize(0);
            lin.warm_stage = {};
            solver.solve(world, false);
        }
        const auto done = static_cast<double>(lin.pcg_iterations - iterations_before);
        state.counters[prefix + "_iteration_ms"] = 1e3 * (lin.seconds_pcg + lin.seconds_solve - seconds_before) / done;
        state.counters[prefix + "_iterations"] = done / 5;
    };
    options.solver = model::Solver::block_jacobi;
    systems::Solve jacobi_solve(options);
    iterations(jacobi_solve, "jacobi");
    state.counters["switch_limit"] = systems::Solve::switch_limit(
        static_cast<double>(world.particles.size()), lin.dofs_per_particle, static_cast<double>(blocks.live_blocks()),
        lin.factor_flops, lin.factor_entries);

    // The same for the incomplete-Cholesky preconditioner: computing and applying its factor,
    // whole iterations from a zero start (the factor computed once, as it serves many solves).
    systems::BlockIncompleteCholesky incomplete;
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < products; ++k) incomplete.compute(lin, lin.values);
    state.counters["ic_compute_ms"] = elapsed_ms(t0, products);
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < products; ++k) incomplete.apply(xm, y);
    state.counters["ic_apply_ms"] = elapsed_ms(t0, products);
    options.solver = model::Solver::incomplete_cholesky;
    systems::Solve incomplete_solve(options);
    lin.preconditioner_values.clear();
    lin.warm_total.resize(0);
    lin.warm_stage = {};
    incomplete_solve.solve(world, false);   // computes the factor
    iterations(incomplete_solve, "ic");
    state.counters["ic_switch_limit"] = systems::Solve::switch_limit(
        static_cast<double>(world.particles.size()), lin.dofs_per_particle, static_cast<double>(blocks.live_blocks()),
        lin.factor_flops, lin.factor_entries, false, true);
}

}  // namespace

BENCHMARK(factorise)
    ->ArgNames({"N", "ordering"})
    ->ArgsProduct({{500, 2000}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

BENCHMARK_MAIN();
