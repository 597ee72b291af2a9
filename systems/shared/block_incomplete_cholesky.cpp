#include "systems/shared/block_incomplete_cholesky.hpp"

#include "engine/model/error.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <string>

namespace systems {

// Rows of U from the block columns of R's upper triangle: block (i, j) of column j's upper
// neighbour of rank r has entry (a, b) at values[col_ptr[d j + b] + d r + a] (linear.hpp).  Only
// blocks with a non-zero entry are kept: the pair list also holds pairs beyond the lubrication
// range and out of contact, whose blocks are zero.
void BlockIncompleteCholesky::build_pattern(const components::Linear& lin, const std::vector<double>& values)
{
    const int d = lin.dofs_per_particle;
    const std::size_t n = lin.upper_count.size(), dd = static_cast<std::size_t>(d) * d;
    d_ = d;
    n_ = n;
    auto entry = [&](std::size_t j, int rank, int a, int b) {
        return values[static_cast<std::size_t>(lin.col_ptr[j * d + static_cast<std::size_t>(b)] + d * rank + a)];
    };
    auto live = [&](std::size_t j, int rank) {
        for (int b = 0; b < d; ++b)
            for (int a = 0; a < d; ++a)
                if (entry(j, rank, a, b) != 0) return true;
        return false;
    };
    auto row_of = [&](std::size_t j, int rank) { return lin.row_index[static_cast<std::size_t>(lin.col_ptr[j * d] + d * rank)] / d; };
    std::vector<int> count(n, 0);
    column_ptr_.assign(n + 1, 0);
    for (std::size_t j = 0; j < n; ++j) {
        int in_column = 0;
        for (int rank = 0; rank < lin.upper_count[j]; ++rank)
            if (live(j, rank)) {
                count[static_cast<std::size_t>(row_of(j, rank))] += 1;
                in_column += 1;
            }
        column_ptr_[j + 1] = column_ptr_[j] + in_column;
    }
    row_ptr_.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) row_ptr_[i + 1] = row_ptr_[i] + count[i];
    col_.assign(static_cast<std::size_t>(row_ptr_.back()), 0);
    upper_.assign(col_.size() * dd, 0.0);
    column_entry_.assign(col_.size(), 0);
    column_row_.assign(col_.size(), 0);
    std::vector<int> fill(row_ptr_.begin(), row_ptr_.end() - 1);
    for (std::size_t j = 0; j < n; ++j) {   // ascending j: each row's blocks come out sorted
        int c = column_ptr_[j];
        for (int rank = 0; rank < lin.upper_count[j]; ++rank) {
            if (!live(j, rank)) continue;
            const int i = row_of(j, rank);
            const int pos = fill[static_cast<std::size_t>(i)]++;
            col_[static_cast<std::size_t>(pos)] = static_cast<int>(j);
            double* block = upper_.data() + static_cast<std::size_t>(pos) * dd;
            for (int b = 0; b < d; ++b)
                for (int a = 0; a < d; ++a) block[a + d * b] = entry(j, rank, a, b);
            column_entry_[static_cast<std::size_t>(c)] = pos;
            column_row_[static_cast<std::size_t>(c)] = i;
            ++c;
        }
    }
}

// Up-looking IC(0), row by row: row i of U takes R's row i less the products U_ki^T U_kj of the
// rows k < i that reach column i, kept only where R's block (i, j) is non-zero; then
// U_ii = chol(D_i)^T and U_ij = U_ii^-T W_ij.  False when a pivot block is not positive definite.
template <int D>
bool BlockIncompleteCholesky::factor(const components::Linear& lin, const std::vector<double>& values, double shift)
{
    using Block = Eigen::Matrix<double, D, D>;
    constexpr std::size_t dd = static_cast<std::size_t>(D) * D;
    std::vector<int> marker(n_, -1);
    diagonal_.assign(n_ * dd, 0.0);
    for (std::size_t i = 0; i < n_; ++i) {
        Block pivot;
        for (int b = 0; b < D; ++b) {
            const double* col = values.data() + lin.col_ptr[i * D + static_cast<std::size_t>(b)] + D * lin.upper_count[i];
            for (int a = 0; a <= b; ++a) pivot(a, b) = pivot(b, a) = col[a];
            pivot(b, b) *= 1 + shift;
        }
        for (int q = row_ptr_[i]; q < row_ptr_[i + 1]; ++q) marker[static_cast<std::size_t>(col_[static_cast<std::size_t>(q)])] = q;
        for (int c = column_ptr_[i]; c < column_ptr_[i + 1]; ++c) {
            const int k = column_row_[static_cast<std::size_t>(c)], at = column_entry_[static_cast<std::size_t>(c)];
            const Eigen::Map<const Block> uki(upper_.data() + static_cast<std::size_t>(at) * dd);
            pivot.noalias() -= uki.transpose() * uki;
            for (int q = at + 1; q < row_ptr_[static_cast<std::size_t>(k) + 1]; ++q) {
                const int target = marker[static_cast<std::size_t>(col_[static_cast<std::size_t>(q)])];
                if (target < 0) continue;   // outside the pattern: dropped
                Eigen::Map<Block>(upper_.data() + static_cast<std::size_t>(target) * dd).noalias() -=
                    uki.transpose() * Eigen::Map<const Block>(upper_.data() + static_cast<std::size_t>(q) * dd);
            }
        }
        Eigen::LLT<Block> llt(pivot);
        if (llt.info() != Eigen::Success) return false;
        const Block lower_inverse = llt.matrixL().solve(Block::Identity());
        for (int q = row_ptr_[i]; q < row_ptr_[i + 1]; ++q) {
            Eigen::Map<Block> uij(upper_.data() + static_cast<std::size_t>(q) * dd);
            uij = lower_inverse * uij;
            marker[static_cast<std::size_t>(col_[static_cast<std::size_t>(q)])] = -1;
        }
        Eigen::Map<Block>(diagonal_.data() + i * dd) = lower_inverse.transpose();   // U_ii^-1, until the rows are scaled
    }
    // U = Delta V with Delta = diag(U_ii) and V_ii = I: U^T U = V^T P V, P_i = U_ii^T U_ii the
    // pivot.  The apply then multiplies by one diagonal block per particle (P_i^-1) instead of two.
    for (std::size_t i = 0; i < n_; ++i) {
        Eigen::Map<Block> inverse(diagonal_.data() + i * dd);
        for (int q = row_ptr_[i]; q < row_ptr_[i + 1]; ++q) {
            Eigen::Map<Block> vij(upper_.data() + static_cast<std::size_t>(q) * dd);
            vij = (inverse * vij).eval();
        }
        inverse = (inverse * inverse.transpose()).eval();   // P_i^-1
    }
    return true;
}

void BlockIncompleteCholesky::compute(const components::Linear& lin, const std::vector<double>& values)
{
    for (double shift : {0.0, 1e-3, 1e-2, 1e-1, 1.0}) {
        build_pattern(lin, values);   // the factorisation overwrites R's blocks with U's
        shift_ = shift;
        if (lin.dofs_per_particle == 6 ? factor<6>(lin, values, shift) : factor<3>(lin, values, shift)) return;
    }
    throw model::NumericalFailure("solve: the incomplete Cholesky factor broke down even with the diagonal scaled by 2; "
                                  "the resistance matrix is not positive definite (the assembly or an input is wrong)");
}

// Forward V^T y = r (gathering each row from the column storage), then backward V z = P^-1 y,
// in place in z.
template <int D>
void BlockIncompleteCholesky::apply_blocks(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const
{
    using Block = Eigen::Matrix<double, D, D>;
    using Segment = Eigen::Matrix<double, D, 1>;
    constexpr std::size_t dd = static_cast<std::size_t>(D) * D;
    z = r;
    for (Eigen::Index column = 0; column < z.cols(); ++column) {
        double* x = z.col(column).data();
        for (std::size_t i = 0; i < n_; ++i) {
            Segment sum = Eigen::Map<const Segment>(x + i * D);
            for (int c = column_ptr_[i]; c < column_ptr_[i + 1]; ++c)
                sum.noalias() -= Eigen::Map<const Block>(upper_.data() + static_cast<std::size_t>(column_entry_[static_cast<std::size_t>(c)]) * dd).transpose() *
                                 Eigen::Map<const Segment>(x + static_cast<std::size_t>(column_row_[static_cast<std::size_t>(c)]) * D);
            Eigen::Map<Segment>(x + i * D) = sum;
        }
        for (std::size_t i = n_; i-- > 0;) {
            Segment sum = Eigen::Map<const Block>(diagonal_.data() + i * dd) * Eigen::Map<const Segment>(x + i * D);
            for (int q = row_ptr_[i]; q < row_ptr_[i + 1]; ++q)
                sum.noalias() -= Eigen::Map<const Block>(upper_.data() + static_cast<std::size_t>(q) * dd) *
                                 Eigen::Map<const Segment>(x + static_cast<std::size_t>(col_[static_cast<std::size_t>(q)]) * D);
            Eigen::Map<Segment>(x + i * D) = sum;
        }
    }
}

void BlockIncompleteCholesky::apply(const Eigen::MatrixXd& r, Eigen::MatrixXd& z) const
{
    if (d_ == 6)
        apply_blocks<6>(r, z);
    else
        apply_blocks<3>(r, z);
}

}  // namespace systems
