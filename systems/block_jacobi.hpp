// block_jacobi.hpp: what the block-Jacobi solve path needs beside the stored upper triangle of R
// (issue 5 item 6): a row-major copy of the whole symmetric matrix, so that the mat-vec runs in
// parallel over rows with a fixed order within each row (bitwise the same on any thread count),
// and the inverses of the particles' diagonal blocks, the preconditioner.  Work and memory are
// linear in N, with no factorisation: the path for large N, where a sparse Cholesky factor of the
// 3D pair network fills faster than N.
#pragma once

#include "components/linear.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace systems {

class FullRows {
public:
    // Rebuild the row pattern and the map from the upper triangle's entries (pattern changes only).
    void build(const components::Linear& linear);
    // Copy the current values (every solve).
    void fill(const components::Linear& linear);
    // y = R x, column by column of x.
    void multiply(const Eigen::MatrixXd& x, Eigen::MatrixXd& y) const;
    std::uint64_t version() const { return version_; }

private:
    std::vector<int> row_ptr_, col_;
    std::vector<double> val_;
    std::vector<int> mirror_;        // per upper entry: its position in the row of its column (-1: diagonal)
    std::vector<int> direct_;        // per upper entry: its position in the row of its row index
    std::uint64_t version_ = ~std::uint64_t{0};
};

class DiagonalBlockInverse {
public:
    // Invert each particle's d x d diagonal block of R (throws NumericalFailure if one is not
    // positive definite: R itself is then not).
    void compute(const components::Linear& linear);
    // z = D^-1 r, column by column.
    void apply(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const;

private:
    int d_ = 6;
    std::vector<double> inverse_;    // per particle a d x d block, column-major
};

}  // namespace systems
