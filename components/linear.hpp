// linear.hpp: the resistance system R dV = b (physics.md 7) in plain arrays.
// R is stored as its upper triangle in compressed-column form (rows sorted in each column);
// the slot map gives each pair and each particle the position of its block in `values`,
// so assembly writes in parallel without locks.  Layout of block column j (particle j):
// for each upper neighbour i < j (ascending) six rows 6i..6i+5, then the diagonal rows
// 6j..6j+b for column 6j+b.  Entry (6i+a, 6j+b) of pair p sits at
// col_ptr[6j+b] + 6*pair_rank[p] + a; diagonal entry (6j+a, 6j+b), a <= b, at
// col_ptr[6j+b] + 6*upper_count[j] + a.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace components {

struct Linear {
    int dofs_per_particle = 6;        // 6 (U, Omega) or 3 (U only, when rotation is elided)
    std::vector<int> col_ptr, row_index;
    std::vector<double> values;
    std::vector<int> pair_rank;       // per pair: rank of i among the upper neighbours of j
    std::vector<int> upper_count;     // per particle: number of upper neighbours
    std::uint64_t pattern_version = 0;  // bumped whenever the pattern changes

    // Right-hand sides by origin (columns: strain, contact, repulsion, and with Brownian forces the
    // thermal force) and their solutions.
    // A solve without the split (no stress wanted) leaves the total in column 0, zeros elsewhere.
    Eigen::MatrixXd rhs;              // n x 3 (4)
    Eigen::MatrixXd solution;         // n x 3 (4); total velocity = row sum

    // What the pcg path carries from solve to solve (saved in checkpoints, so that a resumed run
    // repeats the same iterations): the matrix the stored factor was computed from and its
    // pattern version, the warm starts, and whether the factor is due for renewal.
    std::vector<double> factored_values;   // empty: no factor kept
    std::uint64_t factored_version = 0;
    Eigen::MatrixXd warm_split;            // last split solution (n x 3)
    Eigen::VectorXd warm_total;            // last total velocity (n)
    // Last total solution of each stage of a step (0: the step's first solve, 1: the corrector).
    // With stiff contacts the corrector's velocity differs from the predictor's by much more
    // than either changes from one step to the next, so each stage starts from its own.
    std::array<Eigen::VectorXd, 2> warm_stage;
    // Stress control: each stage's last (total, repulsion's part) pair of solutions (n x 2).
    std::array<Eigen::MatrixXd, 2> warm_stage_rate_free;
    bool refactor_next = true;
    // The incomplete-Cholesky preconditioner (solve.hpp): the matrix it was computed from, its
    // pattern version and the solves it has served since (saved in checkpoints since format 8).
    std::vector<double> preconditioner_values;   // empty: none computed
    std::uint64_t preconditioner_version = 0;
    int preconditioner_age = 0;
    // Implicit springs: the c of the latest assembly, R + c K and b - c K (V_aff - V_ref)
    // (physics.md 8.5); 0 when the springs are explicit.
    double spring_coefficient = 0;

    // Counters (cumulative over the run).
    std::uint64_t analyses = 0;
    std::uint64_t analysed_version = ~std::uint64_t{0};   // the pattern of the latest analysis (none: ~0)
    std::uint64_t factorisations = 0;
    std::uint64_t solves = 0;          // solves by the direct path
    std::uint64_t pcg_solves = 0, pcg_iterations = 0, pcg_fallbacks = 0;
    int last_iterations = 0;           // of the latest solve (0 = direct)
    double last_residual = 0;          // max over columns of ||R x - b|| / ||b|| of the latest solve
    double seconds_assemble = 0, seconds_analyse = 0, seconds_factorise = 0, seconds_solve = 0;
    double seconds_pcg = 0;            // whole time of the pcg solves (their triangular solves included)
    // The latest symbolic analysis: flops of one numeric factorisation and nonzeros of the factor
    // (the automatic solver's cost model reads them; saved in checkpoints since format 3).
    double factor_flops = 0, factor_entries = 0;
    int switch_limit = 0;              // automatic solver by cost: the block-Jacobi iteration limit of the
                                       // latest (or current) solve; saved in checkpoints since format 4
};

}  // namespace components
