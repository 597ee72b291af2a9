#include "systems/shared/block_jacobi.hpp"

#include "engine/model/error.hpp"

#include <Eigen/Cholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <string>

namespace systems {

namespace {

constexpr std::size_t particle_grain = 64;   // tens of blocks on 2 threads at N = 500 (preconditioner)

}  // namespace

void SymmetricBlocks::build(const components::Linear& lin)
{
    const int d = lin.dofs_per_particle;
    const int dd = d * d;
    d_ = d;
    const std::size_t n = lin.upper_count.size();
    block_ptr_.assign(n + 1, 0);
    for (std::size_t j = 0; j < n; ++j) block_ptr_[j + 1] = block_ptr_[j] + lin.upper_count[j] + 1;
    block_row_.assign(static_cast<std::size_t>(block_ptr_.back()), 0);
    val_.assign(block_row_.size() * static_cast<std::size_t>(dd), 0.0);
    direct_.assign(lin.values.size(), 0);
    mirror_.assign(lin.values.size(), -1);
    for (std::size_t j = 0; j < n; ++j) {
        const int upper = lin.upper_count[j];
        const int first = block_ptr_[j];
        const int diagonal = first + upper;
        for (int rank = 0; rank < upper; ++rank)
            block_row_[static_cast<std::size_t>(first + rank)] =
                lin.row_index[static_cast<std::size_t>(lin.col_ptr[j * static_cast<std::size_t>(d)] + d * rank)] / d;
        block_row_[static_cast<std::size_t>(diagonal)] = static_cast<int>(j);
        for (int b = 0; b < d; ++b) {
            const int start = lin.col_ptr[j * static_cast<std::size_t>(d) + static_cast<std::size_t>(b)];
            for (int rank = 0; rank < upper; ++rank)
                for (int a = 0; a < d; ++a)   // entry (d i + a, d j + b) of block (i, j)
                    direct_[static_cast<std::size_t>(start + d * rank + a)] = (first + rank) * dd + a * d + b;
            for (int a = 0; a <= b; ++a) {   // entry (d j + a, d j + b): the diagonal block is stored whole
                const auto k = static_cast<std::size_t>(start + d * upper + a);
                direct_[k] = diagonal * dd + a * d + b;
                mirror_[k] = a == b ? -1 : diagonal * dd + b * d + a;
            }
        }
    }
    version_ = lin.pattern_version;
}

void SymmetricBlocks::fill(const components::Linear& lin)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lin.values.size(), 4096), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const double v = lin.values[k];
            val_[static_cast<std::size_t>(direct_[k])] = v;
            if (mirror_[k] >= 0) val_[static_cast<std::size_t>(mirror_[k])] = v;
        }
    });
    find_live();
}

void SymmetricBlocks::fill_ranges(const components::Linear& lin, const std::vector<std::pair<int, int>>& ranges)
{
    const std::size_t dd = static_cast<std::size_t>(d_ * d_);
    const auto nonzero = [&](std::size_t q) {
        const double* b = val_.data() + q * dd;
        return std::any_of(b, b + dd, [](double v) { return v != 0; });
    };
    bool live_changed = false;
    for (const auto& [first, count] : ranges) {
        const auto q = static_cast<std::size_t>(direct_[static_cast<std::size_t>(first)]) / dd;
        const bool before = nonzero(q);
        for (auto k = static_cast<std::size_t>(first); k < static_cast<std::size_t>(first + count); ++k) {
            const double v = lin.values[k];
            val_[static_cast<std::size_t>(direct_[k])] = v;
            if (mirror_[k] >= 0) val_[static_cast<std::size_t>(mirror_[k])] = v;
        }
        live_changed = live_changed || nonzero(q) != before;
    }
    if (live_changed) find_live();
}

// The pattern holds every listed pair, also those beyond the lubrication range and out of
// contact (the shell between 2 + lub_max_gap and the list cutoff: at uniform density a
// third of the pairs with skin 0.2, half with 0.4): their blocks are zero and the mat-vec
// skips them, which changes no bit of the product (adding an exact 0 to a sum).
void SymmetricBlocks::find_live()
{
    const std::size_t n = block_ptr_.size() - 1;
    const std::size_t dd = static_cast<std::size_t>(d_ * d_);
    live_ptr_.assign(n + 1, 0);
    live_.clear();
    for (std::size_t j = 0; j < n; ++j) {
        const int diagonal = block_ptr_[j + 1] - 1;
        for (int q = block_ptr_[j]; q < diagonal; ++q) {
            const double* b = val_.data() + static_cast<std::size_t>(q) * dd;
            if (std::any_of(b, b + dd, [](double v) { return v != 0; })) live_.push_back(q);
        }
        live_ptr_[j + 1] = static_cast<int>(live_.size());
    }
}

template <int D>
void SymmetricBlocks::multiply_blocks(const Eigen::MatrixXd& x, Eigen::MatrixXd& y) const
{
    using Block = Eigen::Matrix<double, D, D, Eigen::RowMajor>;
    using Segment = Eigen::Matrix<double, D, 1>;
    const std::size_t n = block_ptr_.size() - 1;
    tbb::parallel_for(0, chunks, [&](int c) {
        Eigen::MatrixXd& part = partial_[c];
        part.setZero(x.rows(), x.cols());
        const std::size_t begin = n * static_cast<std::size_t>(c) / chunks, end = n * static_cast<std::size_t>(c + 1) / chunks;
        for (Eigen::Index col = 0; col < x.cols(); ++col) {
            const double* xc = x.col(col).data();
            double* yc = part.col(col).data();
            for (std::size_t j = begin; j != end; ++j) {
                const Eigen::Map<const Segment> xj(xc + j * D);
                const int diagonal = block_ptr_[j + 1] - 1;
                Segment sum = Eigen::Map<const Block>(val_.data() + static_cast<std::size_t>(diagonal) * D * D) * xj;
                for (int live = live_ptr_[j]; live < live_ptr_[j + 1]; ++live) {
                    const int q = live_[static_cast<std::size_t>(live)];
                    const Eigen::Map<const Block> b(val_.data() + static_cast<std::size_t>(q) * D * D);
                    const std::size_t i = static_cast<std::size_t>(block_row_[static_cast<std::size_t>(q)]) * D;
                    Eigen::Map<Segment>(yc + i).noalias() += b * xj;
                    sum.noalias() += b.transpose() * Eigen::Map<const Segment>(xc + i);
                }
                Eigen::Map<Segment>(yc + j * D) += sum;
            }
        }
    });
    y = partial_[0];
    for (int c = 1; c < chunks; ++c) y += partial_[c];
}

void SymmetricBlocks::multiply(const Eigen::MatrixXd& x, Eigen::MatrixXd& y) const
{
    if (d_ == 6)
        multiply_blocks<6>(x, y);
    else
        multiply_blocks<3>(x, y);
}

void DiagonalBlockInverse::compute(const components::Linear& lin)
{
    d_ = lin.dofs_per_particle;
    const int d = d_;
    const std::size_t n = lin.upper_count.size();
    inverse_.resize(n * static_cast<std::size_t>(d * d));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, particle_grain), [&](const tbb::blocked_range<std::size_t>& range) {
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
                throw model::NumericalFailure("solve: the diagonal block of particle " + std::to_string(k) +
                                               " is not positive definite; the assembly or an input is wrong");
            Eigen::Map<Block> inv(inverse_.data() + k * static_cast<std::size_t>(d * d), d, d);
            inv = llt.solve(Block::Identity(d, d));
        }
    });
}

// Fixed-size d x d products: a dynamic-size product of such small blocks costs several times more.
template <int D>
void DiagonalBlockInverse::apply_blocks(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const
{
    using Block = Eigen::Matrix<double, D, D>;
    using Segment = Eigen::Matrix<double, D, 1>;
    const std::size_t n = inverse_.size() / static_cast<std::size_t>(D * D);
    z.resize(r.rows(), r.cols());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, particle_grain), [&](const tbb::blocked_range<std::size_t>& range) {
        for (Eigen::Index col = 0; col < r.cols(); ++col) {
            const double* rc = r.col(col).data();
            double* zc = z.col(col).data();
            for (std::size_t k = range.begin(); k != range.end(); ++k) {
                const Eigen::Map<const Block> inv(inverse_.data() + k * static_cast<std::size_t>(D * D));
                Eigen::Map<Segment>(zc + k * D).noalias() = inv * Eigen::Map<const Segment>(rc + k * D);
            }
        }
    });
}

void DiagonalBlockInverse::apply(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const
{
    if (d_ == 6)
        apply_blocks<6>(r, z);
    else
        apply_blocks<3>(r, z);
}

}  // namespace systems
