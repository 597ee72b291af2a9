// block_incomplete_cholesky.hpp: the incomplete-Cholesky preconditioner of the iterative solves,
// at the level of the particles' d x d blocks: R ~ U^T U with U block upper triangular and no
// block outside the non-zero blocks of R's upper triangle (IC(0) on the pair graph).  Where the
// pair graph has no cycle (a chain, a tree) the factor is exact.  Unlike the diagonal blocks of
// block-Jacobi it couples the particles that touch, which is what stiff contacts (implicit
// springs) and near-contact lubrication make slow to converge (docs/performance.md, "The
// incomplete-Cholesky preconditioner").  Building and applying run in a fixed serial order: the
// same bits on any thread count.
#pragma once

#include "components/linear.hpp"

#include <Eigen/Core>
#include <vector>

namespace systems {

class BlockIncompleteCholesky {
public:
    // Factor the matrix with the pattern of `pattern` and the upper-triangle entries `values`
    // (pattern.values or a copy of them kept from an earlier solve).  A pivot block that is not
    // positive definite (IC(0) of a positive definite matrix can break down) restarts the
    // factorisation with R's diagonal entries scaled by 1 + shift, shift = 1e-3, 1e-2, ..., 1;
    // throws NumericalFailure if even that fails.
    void compute(const components::Linear& pattern, const std::vector<double>& values);
    // z = (U^T U)^-1 r, column by column.
    void apply(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const;
    // Off-diagonal blocks of U (what an apply reads, beside the diagonal).
    std::size_t blocks() const { return col_.size(); }
    // The diagonal scaling the latest factorisation needed (0: none).
    double shift() const { return shift_; }

private:
    int d_ = 6;
    std::size_t n_ = 0;
    double shift_ = 0;
    // Row i of U: its blocks U_ij, j > i ascending, at row_ptr_[i] .. row_ptr_[i + 1], each d x d
    // column-major in upper_.  Once factored, the rows are scaled to V_ij = U_ii^-1 U_ij (U = diag(U_ii) V,
    // V with unit diagonal blocks, so U^T U = V^T P V with P_i = U_ii^T U_ii) and diagonal_ holds P_i^-1.
    std::vector<int> row_ptr_, col_;
    std::vector<double> upper_, diagonal_;
    // Column i of U: the entries (k, i), k < i, as positions in the row storage.
    std::vector<int> column_ptr_, column_entry_, column_row_;
    template <int D>
    bool factor(const components::Linear& pattern, const std::vector<double>& values, double shift);
    template <int D>
    void apply_blocks(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const;
    void build_pattern(const components::Linear& pattern, const std::vector<double>& values);
};

}  // namespace systems
