// solve.hpp: assemble and solve R dV = b (physics.md 4.8, 7) with CHOLMOD.
// Protocol: (1) when the pair list changed (pattern_version), build the upper-triangular
// compressed-column pattern and its slot map, and run the symbolic analysis once;
// (2) every call, write the values in parallel through the slot map (drag + per-pair blocks,
// diagonal blocks gathered per particle in fixed pair order), (3) refactorise numerically,
// (4) solve for the three right-hand sides (strain, contact, repulsion) at once, or for their
// sum when no stress is wanted.  The pcg path skips (3): conjugate gradients preconditioned by
// the latest factor of an earlier matrix, warm-started from the last solution of the same stage
// (predictor or corrector); it refactorises when an iteration count passes a threshold (or the
// pattern changed).  The block-Jacobi and incomplete-Cholesky paths
// never factorise: conjugate gradients preconditioned by the particles' diagonal blocks or by a
// block IC(0) factor of a recent matrix (block_incomplete_cholesky.hpp), with a parallel
// mat-vec (block_jacobi.hpp), falling back to a factorisation only if they fail.  The
// automatic path starts every pattern with incomplete Cholesky and, once a solve needs more than
// switch_iterations, factorises and goes on like pcg until the next neighbour rebuild.  With
// switch_iterations = 0 ("auto") the switch is where the factor path is expected to cost less:
// a cost model in flops (switch_limit below) from the latest symbolic analysis (of the first
// pattern, or of the latest pattern that took the factor path), kept in checkpoints, so the
// decision depends on the run's matrices only and a resumed run repeats it.
// With implicit springs the matrix is R + c K and the contact load b_C - c K (V_aff - V_ref), with
// c = dt (stage 0) or dt / 2 (stage 1, the corrector) (physics.md 8.5).  A re-solve of the
// stick-slip iteration (ContactTrial::partial) writes again only the blocks and loads of the
// contacts its last pass touched and of their particles, and copies only those into the
// mat-vec's blocks: the other values are those the stage's last assembly wrote, bit for bit.
// Reads pair list and geometry, resistance, loads, radii, the step; writes the linear system and the velocities.
#pragma once

#include "engine/runtime/access.hpp"
#include "engine/model/choices.hpp"
#include "components/world.hpp"
#include "systems/shared/block_incomplete_cholesky.hpp"
#include "systems/shared/block_jacobi.hpp"

#include <memory>
#include <utility>
#include <vector>
#include <string_view>

namespace systems {

struct SolveOptions {
    double drag = 1.0;                 // c_sd
    bool rotations = true;             // false: 3 dofs per particle (no torque couples)
    model::Ordering ordering = model::Ordering::automatic;
    model::Solver solver = model::Solver::automatic;
    double tolerance = 1e-6;           // pcg, block_jacobi: relative residual per right-hand side
    int refactor_iterations = 8;       // pcg: refactorise after a solve that needed more
    int max_iterations = 60;           // pcg: give up and factorise beyond this
    int block_jacobi_max_iterations = 5000;   // block_jacobi, incomplete_cholesky: the same
    int preconditioner_refresh = 32;   // incomplete_cholesky (and auto's iterative solves): the solves one
                                       // factor serves before it is computed again from the current matrix
    int switch_iterations = 0;         // automatic: block-Jacobi beyond this factorises and goes on with pcg;
                                       // 0: beyond switch_limit, the cost model's break-even
    bool brownian = false;             // a fourth right-hand side: the step's thermal force (physics.md 16)
    bool implicit_springs = false;     // R + c K with c = dt for a step's first solve (the force where its
                                       // velocity leads) and dt / 2 for the corrector's (physics.md 8.5)
};

// The right-hand sides a solve takes apart: none (the total velocity), the repulsion's from the
// rest (what stress control needs, physics.md 8.7), or all three origins (what the stress parts need).
enum class Columns { total, rate_free, origin };

class Solve {
public:
    static constexpr std::string_view name = "solve";
    static runtime::Access access()
    {
        using F = runtime::Field;
        return {{F::pair_list, F::pair_geometry, F::pair_state, F::resistance, F::contact_load, F::repulsion_load,
                 F::radius, F::integrator_state, F::rate, F::clock,   // clock: named in a failure
                 F::contact_trial,                                     // the re-solves' touched contacts
                 F::brownian, F::rolling_load},
                {F::linear_system, F::velocity}};
    }

    explicit Solve(SolveOptions options = {});
    ~Solve();
    Solve(Solve&&) noexcept;
    Solve& operator=(Solve&&) noexcept;

    // Solve with the split by origin (what the stress needs).
    void operator()(components::World& world) { solve(world, true); }
    // split = false solves for the total velocity only (column 0 of the solution).  `stage`
    // (0: a step's first solve, 1: the corrector's) picks the warm start of an iterative solve.
    void solve(components::World& world, bool split, int stage = 0)
    {
        solve(world, split ? Columns::origin : Columns::total, stage);
    }
    // rate_free solves for the total and the repulsion's part and leaves the solution's columns as
    // (strain + contact, 0, repulsion).
    void solve(components::World& world, Columns columns, int stage);

    // After a checkpoint was loaded into `world`: rebuild the pattern and, when the pcg path
    // kept a factor of the current pattern, refactorise the matrix it was computed from, so
    // the next solve iterates exactly as it would have without the interruption.  The counters
    // do not count this work.
    void restore(components::World& world);

    // Assemble values and right-hand sides only (tests, benchmarks).
    void assemble(components::World& world, int stage = 0);

    const SolveOptions& options() const { return options_; }
    // Right-hand sides by origin: strain, contact, repulsion, and the thermal force when there is one.
    int columns() const { return options_.brownian ? 4 : 3; }

    // The cost model of the automatic switch: the block-Jacobi iterations per solve above which
    // the factor path (a factorisation every few solves, a few iterations preconditioned by it)
    // costs less, for a pattern of n particles with `live_blocks` non-zero off-diagonal blocks
    // whose factor has `factor_flops` and `factor_entries` (CHOLMOD's analysis); implicit springs
    // make the factor go stale sooner.
    // With incomplete_cholesky the iterations are those preconditioned by it (its factor has as many
    // blocks as the mat-vec), else block-Jacobi's.
    static int switch_limit(double n, int dofs_per_particle, double live_blocks, double factor_flops, double factor_entries,
                            bool implicit_springs = false, bool incomplete_cholesky = false);

private:
    struct Cholmod;
    SolveOptions options_;
    std::unique_ptr<Cholmod> cholmod_;
    std::uint64_t built_version_ = ~std::uint64_t{0};
    std::vector<std::int32_t> column_pairs_start_, column_pairs_;  // per particle j: pairs (i, j), i ascending
    bool factor_current_ = false;     // the factor holds numeric values of some matrix of this pattern
    std::uint64_t analysed_version_ = ~std::uint64_t{0};
    SymmetricBlocks blocks_;          // iterative paths: the matrix as dense blocks (their mat-vec)
    DiagonalBlockInverse jacobi_;     // block-Jacobi path: the preconditioner
    BlockIncompleteCholesky incomplete_;   // incomplete-Cholesky path: the preconditioner
    bool incomplete_current_ = false;      // incomplete_ holds the factor of lin.preconditioner_values

    void build_pattern(components::World& world);
    void analyse(components::World& world);
    bool jacobi_now_ = false;         // the solve under way is a block-Jacobi one
    double common_norm_ = 0;          // > 0: every column's residual target is relative to this norm
    bool blocks_current_ = false;     // blocks_ holds the values of the latest assembly
    // How blocks_ stands to the matrix's values: a copy of them, a copy but for the entries in
    // refill_ (a partial assembly since the copy), or neither.
    enum class BlocksCopy { stale, synced, refill_pending } blocks_copy_ = BlocksCopy::stale;
    std::vector<std::pair<int, int>> refill_;   // (first entry, count) of the values a partial assembly wrote
    std::vector<std::int32_t> touched_pairs_, touched_particles_;
    std::vector<std::uint8_t> particle_touched_;
    void copy_blocks(const components::Linear& lin);
    bool keeps_factor() const { return options_.solver == model::Solver::pcg || options_.solver == model::Solver::automatic; }
    // The iterative paths without a factor (block-Jacobi, incomplete Cholesky, auto's first solves).
    bool uses_jacobi() const
    {
        return options_.solver == model::Solver::block_jacobi || options_.solver == model::Solver::incomplete_cholesky ||
               options_.solver == model::Solver::automatic;
    }
    // Their preconditioner: the incomplete Cholesky factor, or the inverse diagonal blocks.
    bool uses_incomplete() const
    {
        return options_.solver == model::Solver::incomplete_cholesky || options_.solver == model::Solver::automatic;
    }
    void prepare_incomplete(components::Linear& lin);
    bool switch_by_cost() const { return options_.solver == model::Solver::automatic && options_.switch_iterations == 0; }
    void factorise(components::World& world);
    void solve_direct(components::World& world, const Eigen::MatrixXd& b, Eigen::MatrixXd& x);
    int solve_pcg(components::World& world, const Eigen::MatrixXd& b, Eigen::MatrixXd& x);   // -1: not converged
    void solve_iteratively(components::World& world, const Eigen::MatrixXd& b, Eigen::MatrixXd& x, Columns columns, int stage,
                           bool jacobi);
    void precondition(const Eigen::MatrixXd& r, Eigen::MatrixXd& z);
    int iteration_limit(const components::Linear& lin) const;
    void apply_factor(const Eigen::MatrixXd& b, Eigen::MatrixXd& x);
    void multiply(components::Linear& lin, const Eigen::MatrixXd& x, Eigen::MatrixXd& y);
    void check_finite(const components::World& world, const Eigen::Ref<const Eigen::MatrixXd>& v, bool forces) const;
    double relative_residual(components::Linear& lin, const Eigen::MatrixXd& b, const Eigen::MatrixXd& x);
};

// y = R x for the stored upper triangle (symmetric product); for residual checks.
Eigen::VectorXd symmetric_multiply(const components::Linear& linear, const Eigen::VectorXd& x);

// The dense symmetric matrix of the stored upper triangle (tests, small N only).
Eigen::MatrixXd dense_matrix(const components::Linear& linear);

// Limit OpenBLAS (CHOLMOD's BLAS) to `threads` threads if OpenBLAS is the loaded BLAS;
// returns false when it is not.  TBB owns the cores; one BLAS thread avoids oversubscription.
bool set_blas_threads(int threads);

}  // namespace systems
