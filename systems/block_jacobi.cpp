#include "systems/block_jacobi.hpp"

#include "engine/error.hpp"

#include <Eigen/Cholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <string>

namespace systems {

namespace {

constexpr std::size_t row_grain = 384;   // 64 particles of 6 dofs: tens of blocks on 2 threads at N = 500

}  // namespace

void FullRows::build(const components::Linear& lin)
{
    const auto n = static_cast<int>(lin.col_ptr.size() - 1);
    const auto upper = lin.row_index.size();
    std::vector<int> count(static_cast<std::size_t>(n) + 1, 0);
    for (int c = 0; c < n; ++c)
        for (int k = lin.col_ptr[static_cast<std::size_t>(c)]; k < lin.col_ptr[static_cast<std::size_t>(c) + 1]; ++k) {
            const int r = lin.row_index[static_cast<std::size_t>(k)];
            count[static_cast<std::size_t>(r)]++;
            if (r != c) count[static_cast<std::size_t>(c)]++;
        }
    row_ptr_.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int r = 0; r < n; ++r) row_ptr_[static_cast<std::size_t>(r) + 1] = row_ptr_[static_cast<std::size_t>(r)] + count[static_cast<std::size_t>(r)];
    col_.assign(static_cast<std::size_t>(row_ptr_.back()), 0);
    val_.assign(col_.size(), 0.0);
    direct_.assign(upper, 0);
    mirror_.assign(upper, -1);
    // Columns in ascending order, rows ascending within each: every row then receives its
    // columns in ascending order (those below the diagonal from its own column first).
    std::vector<int> next(row_ptr_.begin(), row_ptr_.end() - 1);
    for (int c = 0; c < n; ++c)
        for (int k = lin.col_ptr[static_cast<std::size_t>(c)]; k < lin.col_ptr[static_cast<std::size_t>(c) + 1]; ++k) {
            const int r = lin.row_index[static_cast<std::size_t>(k)];
            const int at = next[static_cast<std::size_t>(r)]++;
            col_[static_cast<std::size_t>(at)] = c;
            direct_[static_cast<std::size_t>(k)] = at;
            if (r != c) {
                const int m = next[static_cast<std::size_t>(c)]++;
                col_[static_cast<std::size_t>(m)] = r;
                mirror_[static_cast<std::size_t>(k)] = m;
            }
        }
    version_ = lin.pattern_version;
}

void FullRows::fill(const components::Linear& lin)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lin.values.size(), 4096), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const double v = lin.values[k];
            val_[static_cast<std::size_t>(direct_[k])] = v;
            if (mirror_[k] >= 0) val_[static_cast<std::size_t>(mirror_[k])] = v;
        }
    });
}

void FullRows::multiply(const Eigen::MatrixXd& x, Eigen::MatrixXd& y) const
{
    const auto n = static_cast<std::size_t>(row_ptr_.size() - 1);
    y.resize(x.rows(), x.cols());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, row_grain), [&](const tbb::blocked_range<std::size_t>& range) {
        for (Eigen::Index c = 0; c < x.cols(); ++c) {
            const double* xc = x.col(c).data();
            double* yc = y.col(c).data();
            for (std::size_t r = range.begin(); r != range.end(); ++r) {
                double sum = 0;
                for (int k = row_ptr_[r]; k < row_ptr_[r + 1]; ++k)
                    sum += val_[static_cast<std::size_t>(k)] * xc[col_[static_cast<std::size_t>(k)]];
                yc[r] = sum;
            }
        }
    });
}

void DiagonalBlockInverse::compute(const components::Linear& lin)
{
    d_ = lin.dofs_per_particle;
    const int d = d_;
    const std::size_t n = lin.upper_count.size();
    inverse_.resize(n * static_cast<std::size_t>(d * d));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& range) {
        using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            Block block(d, d);
            for (int b = 0; b < d; ++b) {
                // Diagonal entries of column 6k+b follow its upper neighbours' rows (linear.hpp).
                const double* col = lin.values.data() + lin.col_ptr[k * static_cast<std::size_t>(d) + static_cast<std::size_t>(b)] +
                                    d * lin.upper_count[k];
                for (int a = 0; a <= b; ++a) block(a, b) = block(b, a) = col[a];
            }
            Eigen::LLT<Block> llt(block);
            if (llt.info() != Eigen::Success)
                throw engine::NumericalFailure("solve: the diagonal block of particle " + std::to_string(k) +
                                               " is not positive definite; the assembly or an input is wrong");
            Eigen::Map<Block> inv(inverse_.data() + k * static_cast<std::size_t>(d * d), d, d);
            inv = llt.solve(Block::Identity(d, d));
        }
    });
}

void DiagonalBlockInverse::apply(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const
{
    const int d = d_;
    const std::size_t n = inverse_.size() / static_cast<std::size_t>(d * d);
    z.resize(r.rows(), r.cols());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const Eigen::Map<const Eigen::MatrixXd> inv(inverse_.data() + k * static_cast<std::size_t>(d * d), d, d);
            const auto row = static_cast<Eigen::Index>(k) * d;
            z.middleRows(row, d).noalias() = inv * r.middleRows(row, d);
        }
    });
}

}  // namespace systems
