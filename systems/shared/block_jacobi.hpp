// block_jacobi.hpp: what the block-Jacobi solve path needs beside the stored upper triangle of R:
// a block copy of the upper triangle, so that the mat-vec runs as small dense
// products in a fixed order (bitwise the same on any thread count; the factor-preconditioned
// path iterates with it too), and the inverses of the particles' diagonal blocks, the preconditioner.  Work and memory are
// linear in N, with no factorisation: the path for large N, where a sparse Cholesky factor of the
// 3D pair network fills faster than N.
#pragma once

#include "components/linear.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <utility>
#include <vector>

namespace systems {

class SymmetricBlocks {
public:
    // Rebuild the block pattern and the map from the upper triangle's entries (pattern changes only).
    void build(const components::Linear& linear);
    // Copy the current values (every solve).
    void fill(const components::Linear& linear);
    // Copy the values of the upper triangle's entries [first, first + count) of each range only,
    // each range within one block (the rest are as the last fill left them).
    void fill_ranges(const components::Linear& linear, const std::vector<std::pair<int, int>>& ranges);
    // y = R x, column by column of x.
    void multiply(const Eigen::MatrixXd& x, Eigen::MatrixXd& y) const;
    std::uint64_t version() const { return version_; }
    // Off-diagonal blocks that are not zero in the latest fill (what a mat-vec reads).
    std::size_t live_blocks() const { return live_.size(); }

private:
    // Particle j's block column: its upper pairs' blocks (i, j), i < j, then its diagonal block,
    // each a d x d row-major block in val_ with one index per block.  Each block is read once
    // per mat-vec and used for both (i, j) and (j, i): half the memory traffic of storing both.
    // The particles are cut into a fixed number of chunks, each adding into its own copy of y,
    // summed in a fixed order: bitwise the same on any thread count.
    static constexpr int chunks = 2;
    int d_ = 6;
    std::vector<int> block_ptr_, block_row_;
    std::vector<double> val_;
    std::vector<int> direct_;        // per upper entry: its position in val_
    std::vector<int> mirror_;        // per upper entry: the position of its transpose (-1: none stored)
    std::vector<int> live_ptr_, live_;   // per block column: its off-diagonal blocks that are not zero (fill)
    mutable Eigen::MatrixXd partial_[chunks];
    std::uint64_t version_ = ~std::uint64_t{0};
    void find_live();
    template <int D>
    void multiply_blocks(const Eigen::MatrixXd& x, Eigen::MatrixXd& y) const;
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
    template <int D>
    void apply_blocks(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const;
};

}  // namespace systems
