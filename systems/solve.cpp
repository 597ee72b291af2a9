#include "systems/solve.hpp"

#include "engine/model/error.hpp"
#include "systems/shared/contact_stiffness.hpp"
#include "systems/shared/rolling_stiffness.hpp"
#include "systems/shared/solution_velocities.hpp"

#include <cholmod.h>
#include <dlfcn.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <numeric>
#include <string>

namespace systems {

struct Solve::Cholmod {
    cholmod_common common{};
    cholmod_factor* factor = nullptr;
    cholmod_dense *x = nullptr, *y = nullptr, *e = nullptr;   // workspace reused by cholmod_solve2
    Cholmod() { cholmod_start(&common); }
    ~Cholmod()
    {
        for (cholmod_dense** d : {&x, &y, &e})
            if (*d) cholmod_free_dense(d, &common);
        if (factor) cholmod_free_factor(&factor, &common);
        cholmod_finish(&common);
    }
};

Solve::Solve(SolveOptions options) : options_(options), cholmod_(std::make_unique<Cholmod>())
{
    auto& c = cholmod_->common;
    c.supernodal = CHOLMOD_SUPERNODAL;
    c.final_ll = 1;
    if (options_.ordering == model::Ordering::cholmod) return;   // CHOLMOD's defaults (AMD, METIS if it fills much)
    // METIS measured fastest for these matrices at N = 500 and beyond (docs/performance.md).
    c.nmethods = 1;
    c.method[0].ordering = options_.ordering == model::Ordering::amd ? CHOLMOD_AMD : CHOLMOD_METIS;
    c.postorder = 1;
}

Solve::~Solve() = default;
Solve::Solve(Solve&&) noexcept = default;
Solve& Solve::operator=(Solve&&) noexcept = default;

namespace {

double since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

cholmod_sparse view_sparse(components::Linear& linear)
{
    const auto n = static_cast<std::size_t>(linear.col_ptr.size() - 1);
    cholmod_sparse a{};
    a.nrow = n;
    a.ncol = n;
    a.nzmax = linear.values.size();
    a.p = linear.col_ptr.data();
    a.i = linear.row_index.data();
    a.x = linear.values.data();
    a.stype = 1;   // upper triangle stored
    a.itype = CHOLMOD_INT;
    a.xtype = CHOLMOD_REAL;
    a.dtype = CHOLMOD_DOUBLE;
    a.sorted = 1;
    a.packed = 1;
    return a;
}

}  // namespace

void Solve::build_pattern(components::World& world)
{
    const auto& pairs = world.pairs;
    auto& lin = world.linear;
    const int d = options_.rotations ? 6 : 3;
    const std::size_t n = world.particles.size();
    lin.dofs_per_particle = d;

    // Pairs by column particle j, ordered by i.
    lin.upper_count.assign(n, 0);
    for (std::size_t p = 0; p < pairs.size(); ++p) lin.upper_count[static_cast<std::size_t>(pairs.j[p])]++;
    column_pairs_start_.assign(n + 1, 0);
    for (std::size_t k = 0; k < n; ++k) column_pairs_start_[k + 1] = column_pairs_start_[k] + lin.upper_count[k];
    column_pairs_.assign(pairs.size(), 0);
    std::vector<std::int32_t> fill(column_pairs_start_.begin(), column_pairs_start_.end() - 1);
    for (std::size_t p = 0; p < pairs.size(); ++p)
        column_pairs_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pairs.j[p])]++)] = static_cast<std::int32_t>(p);
    lin.pair_rank.assign(pairs.size(), 0);
    for (std::size_t k = 0; k < n; ++k) {
        auto first = column_pairs_.begin() + column_pairs_start_[k], last = column_pairs_.begin() + column_pairs_start_[k + 1];
        std::sort(first, last, [&](std::int32_t a, std::int32_t b) { return pairs.i[static_cast<std::size_t>(a)] < pairs.i[static_cast<std::size_t>(b)]; });
        int rank = 0;
        for (auto it = first; it != last; ++it) lin.pair_rank[static_cast<std::size_t>(*it)] = rank++;
    }

    // Column pointers and row indices.
    const std::size_t dofs = n * static_cast<std::size_t>(d);
    lin.col_ptr.assign(dofs + 1, 0);
    for (std::size_t k = 0; k < n; ++k)
        for (int b = 0; b < d; ++b) {
            const std::size_t col = k * static_cast<std::size_t>(d) + static_cast<std::size_t>(b);
            lin.col_ptr[col + 1] = lin.col_ptr[col] + d * lin.upper_count[k] + b + 1;
        }
    lin.row_index.assign(static_cast<std::size_t>(lin.col_ptr.back()), 0);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t k) {
        for (int b = 0; b < d; ++b) {
            int pos = lin.col_ptr[k * static_cast<std::size_t>(d) + static_cast<std::size_t>(b)];
            for (int q = column_pairs_start_[k]; q < column_pairs_start_[k + 1]; ++q) {
                const int i = pairs.i[static_cast<std::size_t>(column_pairs_[static_cast<std::size_t>(q)])];
                for (int a = 0; a < d; ++a) lin.row_index[static_cast<std::size_t>(pos++)] = d * i + a;
            }
            for (int a = 0; a <= b; ++a) lin.row_index[static_cast<std::size_t>(pos++)] = d * static_cast<int>(k) + a;
        }
    });
    lin.values.assign(lin.row_index.size(), 0.0);
    lin.rhs.setZero(static_cast<Eigen::Index>(dofs), columns());
    lin.solution.setZero(static_cast<Eigen::Index>(dofs), columns());
    built_version_ = lin.pattern_version;
    if (uses_jacobi() || keeps_factor()) blocks_.build(lin);   // the iterative paths' mat-vec
    blocks_copy_ = BlocksCopy::stale;
    // Block-Jacobi first: analysis only if a solve falls back, or once for the cost model's inputs
    // (the latest analysis serves the patterns after it: they differ by a few pairs).
    if (!uses_jacobi() || (switch_by_cost() && lin.factor_flops == 0)) analyse(world);
}

// Symbolic analysis (ordering, elimination tree, supernodes) for the current pattern.
void Solve::analyse(components::World& world)
{
    auto& lin = world.linear;
    auto& cm = *cholmod_;
    if (cm.factor) cholmod_free_factor(&cm.factor, &cm.common);
    cholmod_sparse a = view_sparse(lin);
    const auto t0 = std::chrono::steady_clock::now();
    cm.factor = cholmod_analyze(&a, &cm.common);
    lin.seconds_analyse += since(t0);
    if (!cm.factor || cm.common.status < CHOLMOD_OK)
        throw model::Error("solve: CHOLMOD symbolic analysis failed (status " + std::to_string(cm.common.status) + ")");
    // A pattern analysed before an interruption and again after it counts once, as in the run left alone.
    if (lin.analysed_version != lin.pattern_version) lin.analyses += 1;
    lin.analysed_version = lin.pattern_version;
    lin.factor_flops = cm.common.fl;
    lin.factor_entries = cm.common.lnz;
    analysed_version_ = lin.pattern_version;
}

void Solve::assemble(components::World& world, int stage)
{
    blocks_current_ = false;
    const bool rebuild = built_version_ != world.linear.pattern_version || world.linear.pair_rank.size() != world.pairs.size();
    if (rebuild) build_pattern(world);
    const auto& pairs = world.pairs;
    const auto& inter = world.interactions;
    const auto& radius = world.particles.radius;
    const auto& pp = world.particle_pairs;
    auto& lin = world.linear;
    const int d = lin.dofs_per_particle;
    const std::size_t n = world.particles.size();
    const double drag = options_.drag;
    // Systems a scene does not need are not built: their loads are then absent (zero).
    const bool has_contact = static_cast<std::size_t>(inter.load_contact.cols()) == pairs.size();
    const bool has_repulsion = inter.repulsion.size() == pairs.size();
    // The step's thermal force, while one is drawn (BrownianForce; the stage solves of a step).
    const bool brownian = options_.brownian && world.brownian.drawn;
    if (options_.brownian && !brownian) lin.rhs.col(3).setZero();
    // Implicit springs: R + c K, and the contact load less c K (V_aff - V_ref).
    const bool stiff = options_.implicit_springs && has_contact && inter.has_stiffness(pairs.size());
    const double c = stiff ? (stage == 0 ? 1.0 : 0.5) * world.integrator.dt_pending : 0.0;
    lin.spring_coefficient = c;
    const bool turned = stiff && inter.has_direction;
    // Rolling and twisting springs (physics.md 5.8): their torques with the contact load, their
    // stiffness on the rotations with the contact springs'.
    const auto& rolling = world.rolling;
    const bool has_rolling = rolling.enabled && static_cast<std::size_t>(rolling.torque.cols()) == pairs.size();
    const bool stiff_rolling = stiff && has_rolling && rolling.stiffness_rolling.size() == pairs.size();
    const auto spring_block = [&](std::size_t p, int ab) {
        const auto col = static_cast<Eigen::Index>(p);
        components::Block6 k =
            turned ? stiffness::block(inter.stiffness_normal[p], inter.stiffness_tangential[p], radius[pairs.i[p]],
                                      radius[pairs.j[p]], pairs.normal.col(col), ab, inter.stiffness_direction.col(col))
                   : stiffness::block(inter.stiffness_normal[p], inter.stiffness_tangential[p], radius[pairs.i[p]],
                                      radius[pairs.j[p]], pairs.normal.col(col), ab);
        if (stiff_rolling)
            k.bottomRightCorner<3, 3>() += rolling_stiffness::block(rolling.stiffness_rolling[p], rolling.stiffness_twisting[p],
                                                                   pairs.normal.col(col), ab);
        return k;
    };

    // Where column b of particle k's block column holds pair p's off-diagonal block, and where
    // it holds k's diagonal block (its upper triangle).
    const auto column = [&](std::size_t k, int b) { return lin.col_ptr[k * static_cast<std::size_t>(d) + static_cast<std::size_t>(b)]; };
    const auto off_diagonal_start = [&](std::size_t k, std::size_t p, int b) { return column(k, b) + d * lin.pair_rank[p]; };
    const auto diagonal_start = [&](std::size_t k, int b) { return column(k, b) + d * lin.upper_count[k]; };

    // The off-diagonal block of pair p in column k = j: R^{ij}, with c K^{ij} for a contact.
    const auto off_diagonal = [&](std::size_t k, std::size_t p) {
        components::Block6 stiffened;
        const bool springs = c > 0 && pairs.contact[p];
        if (springs) stiffened = inter.block_ij[p] + c * spring_block(p, model::resistance::ij);
        const auto& blk = springs ? stiffened : inter.block_ij[p];
        for (int b = 0; b < d; ++b) {
            double* col = lin.values.data() + off_diagonal_start(k, p, b);
            for (int a = 0; a < d; ++a) col[a] = blk(a, b);
        }
    };
    // Particle k's diagonal block: drag plus R^{ii} / R^{jj} of every pair of k, in pair order;
    // its right-hand sides gathered the same way.
    const auto diagonal = [&](std::size_t k) {
        components::Block6 diag = components::Block6::Zero();
        const double ak = radius[static_cast<Eigen::Index>(k)];
        for (int a = 0; a < 3; ++a) {
            diag(a, a) = drag * ak;
            diag(a + 3, a + 3) = drag * 4.0 / 3.0 * ak * ak * ak;
        }
        Eigen::Matrix<double, 6, 3> load = Eigen::Matrix<double, 6, 3>::Zero();
        for (int q = pp.start[k]; q < pp.start[k + 1]; ++q) {
            const auto p = static_cast<std::size_t>(pp.pair[static_cast<std::size_t>(q)]);
            const auto col = static_cast<Eigen::Index>(p);
            const bool second = pp.second[static_cast<std::size_t>(q)] != 0;
            const int off = second ? 6 : 0;
            // A pair neither lubricated nor in contact has zero blocks (lubrication writes them from
            // zeta and ell): skipping them saves their memory traffic, a third to a half of the pairs.
            if (pairs.contact[p] || inter.zeta[p] != 0 || inter.ell[p] != 0) diag += second ? inter.block_jj[p] : inter.block_ii[p];
            load.col(0) += inter.load_strain.col(col).segment<6>(off);
            if (has_contact) load.col(1) += inter.load_contact.col(col).segment<6>(off);
            if (has_rolling) load.col(1).tail<3>() += rolling.torque.col(col).segment<3>(off / 2);
            if (c > 0 && pairs.contact[p]) {
                diag += c * spring_block(p, second ? model::resistance::jj : model::resistance::ii);
                load.col(1) -= c * inter.stiffness_load.col(col).segment<6>(off);
                if (stiff_rolling) load.col(1).tail<3>() -= c * rolling.stiffness_torque.col(col).segment<3>(off / 2);
            }
            if (has_repulsion)
                load.col(2).head<3>() -= (second ? -inter.repulsion[p] : inter.repulsion[p]) * pairs.normal.col(col);
        }
        for (int b = 0; b < d; ++b) {
            double* col = lin.values.data() + diagonal_start(k, b);
            for (int a = 0; a <= b; ++a) col[a] = diag(a, b);
        }
        lin.rhs.block(static_cast<Eigen::Index>(k) * d, 0, d, 3) = load.topRows(d);
        if (brownian) lin.rhs.block(static_cast<Eigen::Index>(k) * d, 3, d, 1) = world.brownian.force.col(static_cast<Eigen::Index>(k)).head(d);
    };

    // A re-solve of the stick-slip iteration: only the touched contacts' loads and blocks changed
    // since the stage's last assembly, so only their blocks and their particles' columns change.
    const auto& trial = world.contact_trial;
    if (!rebuild && trial.active && trial.partial && trial.touched.size() == pairs.size()) {
        touched_pairs_.clear();
        touched_particles_.clear();
        particle_touched_.assign(n, 0);
        for (std::size_t p = 0; p < pairs.size(); ++p) {
            if (!trial.touched[p]) continue;
            touched_pairs_.push_back(static_cast<std::int32_t>(p));
            for (const int k : {pairs.i[p], pairs.j[p]})
                if (!particle_touched_[static_cast<std::size_t>(k)]) {
                    particle_touched_[static_cast<std::size_t>(k)] = 1;
                    touched_particles_.push_back(k);
                }
        }
        tbb::parallel_for(std::size_t{0}, touched_pairs_.size(), [&](std::size_t q) {
            const auto p = static_cast<std::size_t>(touched_pairs_[q]);
            off_diagonal(static_cast<std::size_t>(pairs.j[p]), p);
        });
        tbb::parallel_for(std::size_t{0}, touched_particles_.size(),
                          [&](std::size_t q) { diagonal(static_cast<std::size_t>(touched_particles_[q])); });
        // What the mat-vec's copy must take again.
        refill_.clear();
        for (const std::int32_t p : touched_pairs_) {
            const auto pair = static_cast<std::size_t>(p);
            for (int b = 0; b < d; ++b) refill_.emplace_back(off_diagonal_start(static_cast<std::size_t>(pairs.j[pair]), pair, b), d);
        }
        for (const std::int32_t k : touched_particles_)
            for (int b = 0; b < d; ++b) refill_.emplace_back(diagonal_start(static_cast<std::size_t>(k), b), b + 1);
        blocks_copy_ = blocks_copy_ == BlocksCopy::synced ? BlocksCopy::refill_pending : BlocksCopy::stale;
        return;
    }

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            for (int q = column_pairs_start_[k]; q < column_pairs_start_[k + 1]; ++q)
                off_diagonal(k, static_cast<std::size_t>(column_pairs_[static_cast<std::size_t>(q)]));
            diagonal(k);
        }
    });
    blocks_copy_ = BlocksCopy::stale;
}

// The mat-vec's blocks from the matrix's values: the entries a partial assembly wrote, or all.
void Solve::copy_blocks(const components::Linear& lin)
{
    if (blocks_copy_ == BlocksCopy::refill_pending && blocks_.version() == lin.pattern_version)
        blocks_.fill_ranges(lin, refill_);
    else
        blocks_.fill(lin);
    blocks_copy_ = BlocksCopy::synced;
}

namespace {

// A dense CHOLMOD view of an Eigen column-major matrix (no copy).
cholmod_dense view_dense(const Eigen::MatrixXd& m)
{
    cholmod_dense d{};
    d.nrow = static_cast<std::size_t>(m.rows());
    d.ncol = static_cast<std::size_t>(m.cols());
    d.nzmax = d.nrow * d.ncol;
    d.d = d.nrow;
    d.x = const_cast<double*>(m.data());
    d.xtype = CHOLMOD_REAL;
    d.dtype = CHOLMOD_DOUBLE;
    return d;
}

}  // namespace

void Solve::factorise(components::World& world)
{
    auto& lin = world.linear;
    auto& cm = *cholmod_;
    if (analysed_version_ != lin.pattern_version) analyse(world);
    cholmod_sparse a = view_sparse(lin);
    const auto t0 = std::chrono::steady_clock::now();
    cholmod_factorize(&a, cm.factor, &cm.common);
    lin.seconds_factorise += since(t0);
    lin.factorisations += 1;
    if (cm.common.status == CHOLMOD_NOT_POSDEF || cm.common.status < CHOLMOD_OK) {
        factor_current_ = false;
        // CHOLMOD's minor counts columns of the permuted matrix: map it back to a dof.
        long minor = static_cast<long>(cm.factor->minor);
        if (cm.factor->Perm && minor >= 0 && static_cast<std::size_t>(minor) < cm.factor->n)
            minor = static_cast<const int*>(cm.factor->Perm)[minor];
        throw model::NumericalFailure("solve: the resistance matrix is not positive definite (CHOLMOD status " +
                            std::to_string(cm.common.status) + ", failed at dof " + std::to_string(minor) +
                            ", particle " + std::to_string(minor / lin.dofs_per_particle) +
                            ") at step " + std::to_string(world.clock.step) + ", strain " +
                            std::to_string(world.clock.time) + "; the assembly or an input is wrong");
    }
    factor_current_ = true;
    lin.refactor_next = false;
    if (keeps_factor()) {
        lin.factored_values = lin.values;
        lin.factored_version = lin.pattern_version;
    }
}

void Solve::restore(components::World& world)
{
    auto& lin = world.linear;
    const auto analyses = lin.analyses, factorisations = lin.factorisations;
    const double analyse = lin.seconds_analyse, factorise_s = lin.seconds_factorise;
    const Eigen::MatrixXd solution = lin.solution;
    factor_current_ = false;
    incomplete_current_ = false;   // recomputed from lin.preconditioner_values at the next solve
    blocks_copy_ = BlocksCopy::stale;
    built_version_ = ~std::uint64_t{0};
    analysed_version_ = ~std::uint64_t{0};
    const bool kept = keeps_factor() && !lin.factored_values.empty() &&
                      lin.factored_version == lin.pattern_version;
    if (kept) {
        std::vector<double> values = lin.factored_values;
        build_pattern(world);
        if (values.size() != lin.values.size())
            throw model::Error("checkpoint: the stored factor does not match the pair list");
        lin.values = std::move(values);
        const bool refactor = lin.refactor_next;
        factorise(world);
        lin.refactor_next = refactor;
    }
    lin.solution = solution;
    lin.analyses = analyses;
    lin.factorisations = factorisations;
    lin.seconds_analyse = analyse;
    lin.seconds_factorise = factorise_s;
}

// x = L^-T L^-1 b with the stored factor (of this or an earlier matrix).
void Solve::apply_factor(const Eigen::MatrixXd& b, Eigen::MatrixXd& x)
{
    auto& cm = *cholmod_;
    cholmod_dense bd = view_dense(b);
    if (!cholmod_solve2(CHOLMOD_A, cm.factor, &bd, nullptr, &cm.x, nullptr, &cm.y, &cm.e, &cm.common))
        throw model::Error("solve: CHOLMOD triangular solve failed");
    x.resize(b.rows(), b.cols());
    std::copy_n(static_cast<const double*>(cm.x->x), b.size(), x.data());
}

// The iterations a solve may take before it falls back to a factorisation.
int Solve::iteration_limit(const components::Linear& lin) const
{
    if (!jacobi_now_) return options_.max_iterations;
    if (options_.solver != model::Solver::automatic) return options_.block_jacobi_max_iterations;
    return switch_by_cost() ? lin.switch_limit : options_.switch_iterations;
}

// Costs in flops at the speed of the block mat-vec (docs/performance.md, "The automatic switch
// by cost"), measured on one core in the study's thickened shear run at N = 500 (perf) and with
// bench/solver_bench: a block-Jacobi iteration costs its mat-vec and preconditioner flops plus
// about 20 flops per dof of vector work (44 us there, as in the bench); the numeric
// factorisation runs its flops about 2x faster than the mat-vec (dense supernodal kernels; the
// bench: 2.1x at N = 500, 3.1x at 2000); a triangular solve pair costs 4 flops per factor entry
// at 1/1.25 of the mat-vec's speed (0.5 ms per apply in that run).  The factor path is taken at
// what pcg did there: a factorisation every 10 solves and 7 iterations per solve.  With implicit
// springs the matrix changes faster (dt K of a contact changes when it sticks, slides or opens):
// pcg at N = 500, kn 1e5 and 3e5, refactorises every 4.1 and 2.9 solves and takes 5.7 and 8.0
// iterations per solve (docs/performance.md), taken as 3 and 8.
int Solve::switch_limit(double n, int d, double live_blocks, double factor_flops, double factor_entries,
                        bool implicit_springs, bool incomplete_cholesky)
{
    constexpr double factor_speedup = 2, triangular_slowdown = 1.25, vector_flops_per_dof = 20;
    const double solves_per_factor = implicit_springs ? 3 : 10, factor_iterations = implicit_springs ? 8 : 7;
    const double dd = static_cast<double>(d) * d;
    const double matvec = 2 * dd * (2 * live_blocks + n), vectors = vector_flops_per_dof * d * n;
    // Incomplete Cholesky: two triangular sweeps over as many blocks as the mat-vec, each with its
    // diagonal blocks, at the mat-vec's speed.
    const double preconditioner = incomplete_cholesky ? 2 * dd * (2 * live_blocks + 2 * n) : 2 * dd * n;
    const double jacobi_iteration = matvec + preconditioner + vectors;
    const double factor_iteration = matvec + triangular_slowdown * 4 * factor_entries + vectors;
    const double factor_solve = factor_flops / factor_speedup / solves_per_factor + factor_iterations * factor_iteration;
    return static_cast<int>(std::clamp(std::ceil(factor_solve / jacobi_iteration), 1.0, 5000.0));
}

// z = M^-1 r: the stored factor (pcg) or the inverse diagonal blocks (block-Jacobi).
void Solve::precondition(const Eigen::MatrixXd& r, Eigen::MatrixXd& z)
{
    if (jacobi_now_ && uses_incomplete())
        incomplete_.apply(r, z);
    else if (jacobi_now_)
        jacobi_.apply(r, z);
    else
        apply_factor(r, z);
}

// y = R x with the current values (bitwise reproducible: serial, or blocks in fixed chunks).
void Solve::multiply(components::Linear& lin, const Eigen::MatrixXd& x, Eigen::MatrixXd& y)
{
    if (blocks_current_ && blocks_.version() == lin.pattern_version) {   // filled for this solve
        blocks_.multiply(x, y);
        return;
    }
    auto& cm = *cholmod_;
    cholmod_sparse a = view_sparse(lin);
    y.setZero(x.rows(), x.cols());
    cholmod_dense xd = view_dense(x), yd = view_dense(y);
    double one[2] = {1, 0}, zero[2] = {0, 0};
    cholmod_sdmult(&a, 0, one, zero, &xd, &yd, &cm.common);
}

// A non-finite force or velocity must stop the run before it moves any particle (style.md 9).
// The forces are checked before solving: an iterative solve would take an infinite residual
// target as met and return its warm start.
void Solve::check_finite(const components::World& world, const Eigen::Ref<const Eigen::MatrixXd>& v, bool forces) const
{
    if (v.allFinite()) return;
    Eigen::Index k = 0;
    while (k < v.rows() && v.row(k).allFinite()) ++k;
    const int d = world.linear.dofs_per_particle;
    const bool linear = k % d < 3;
    const std::string what = forces ? (linear ? "force" : "torque") : (linear ? "velocity" : "angular velocity");
    throw model::NumericalFailure("solve: non-finite " + what + " of particle " + std::to_string(k / d) +
                                   " at step " + std::to_string(world.clock.step) + ", strain " +
                                   std::to_string(world.clock.time) + " (a force, a radius or the matrix is not finite)");
}

double Solve::relative_residual(components::Linear& lin, const Eigen::MatrixXd& b, const Eigen::MatrixXd& x)
{
    Eigen::MatrixXd r;
    multiply(lin, x, r);
    r -= b;
    double worst = 0;
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
        const double nb = b.col(c).norm();
        if (nb > 0) worst = std::max(worst, r.col(c).norm() / nb);
    }
    return worst;
}

void Solve::solve_direct(components::World& world, const Eigen::MatrixXd& b, Eigen::MatrixXd& x)
{
    auto& lin = world.linear;
    factorise(world);
    const auto t0 = std::chrono::steady_clock::now();
    apply_factor(b, x);
    lin.solves += 1;
    lin.seconds_solve += since(t0);
    lin.last_iterations = 0;
}

// Conjugate gradients on every column at once (each with its own step lengths), preconditioned
// by the stored factor or the diagonal blocks.  Returns the iterations, or -1 when some column
// did not converge.
int Solve::solve_pcg(components::World& world, const Eigen::MatrixXd& b, Eigen::MatrixXd& x)
{
    auto& lin = world.linear;
    const Eigen::Index m = b.cols();
    Eigen::VectorXd target(m), rz(m);
    std::vector<bool> active(static_cast<std::size_t>(m));
    Eigen::MatrixXd r, z, p, q;
    multiply(lin, x, r);
    r = b - r;
    auto converged = [&](Eigen::Index c) { return r.col(c).norm() <= target[c]; };
    bool any = false;
    for (Eigen::Index c = 0; c < m; ++c) {
        target[c] = options_.tolerance * (common_norm_ > 0 ? common_norm_ : b.col(c).norm());
        if (target[c] == 0) x.col(c).setZero();
        active[static_cast<std::size_t>(c)] = target[c] > 0 && !converged(c);
        any = any || active[static_cast<std::size_t>(c)];
    }
    if (!any) return 0;
    const auto t_solve = [&](const Eigen::MatrixXd& in, Eigen::MatrixXd& out) {
        const auto t0 = std::chrono::steady_clock::now();
        precondition(in, out);
        lin.seconds_solve += since(t0);
    };
    const int max_iterations = iteration_limit(lin);
    t_solve(r, z);
    p = z;
    for (Eigen::Index c = 0; c < m; ++c) rz[c] = r.col(c).dot(z.col(c));
    for (int it = 1; it <= max_iterations; ++it) {
        multiply(lin, p, q);
        any = false;
        for (Eigen::Index c = 0; c < m; ++c) {
            if (!active[static_cast<std::size_t>(c)]) continue;
            const double pq = p.col(c).dot(q.col(c));
            if (!(pq > 0)) {   // exhausted (round-off) or not positive definite: stop this column
                active[static_cast<std::size_t>(c)] = false;
                continue;
            }
            const double alpha = rz[c] / pq;
            x.col(c) += alpha * p.col(c);
            r.col(c) -= alpha * q.col(c);
            active[static_cast<std::size_t>(c)] = !converged(c);
            any = any || active[static_cast<std::size_t>(c)];
        }
        if (!any) {
            for (Eigen::Index c = 0; c < m; ++c)
                if (target[c] > 0 && !converged(c)) return -1;
            return it;
        }
        t_solve(r, z);
        for (Eigen::Index c = 0; c < m; ++c) {
            if (!active[static_cast<std::size_t>(c)]) continue;
            const double rz_new = r.col(c).dot(z.col(c));
            p.col(c) = z.col(c) + (rz_new / rz[c]) * p.col(c);
            rz[c] = rz_new;
        }
    }
    return -1;
}

// The incomplete factor serves preconditioner_refresh solves of one pattern, then is computed
// again from the current matrix: a factor some tens of steps old preconditions as well as a fresh
// one (docs/performance.md), and computing it costs several iterations.  It is a function of the
// matrix kept in lin.preconditioner_values, so a resumed run recomputes the same factor.
void Solve::prepare_incomplete(components::Linear& lin)
{
    const bool due = lin.preconditioner_values.size() != lin.values.size() || lin.preconditioner_version != lin.pattern_version ||
                     lin.preconditioner_age >= options_.preconditioner_refresh;
    if (due) {
        lin.preconditioner_values = lin.values;
        lin.preconditioner_version = lin.pattern_version;
        lin.preconditioner_age = 0;
        incomplete_current_ = false;
    }
    if (!incomplete_current_) incomplete_.compute(lin, lin.preconditioner_values);
    incomplete_current_ = true;
    lin.preconditioner_age += 1;
}

// The pcg or block-Jacobi solve, warm-started from the last split solution, or from the last
// total solution of the same stage (the last total velocity until the stage has one); a solve
// that does not converge falls back to a factorisation.
void Solve::solve_iteratively(components::World& world, const Eigen::MatrixXd& b, Eigen::MatrixXd& x, Columns columns,
                              int stage, bool jacobi)
{
    auto& lin = world.linear;
    const Eigen::Index dofs = b.rows();
    const Eigen::VectorXd& stage_warm = lin.warm_stage[static_cast<std::size_t>(stage)];
    const Eigen::MatrixXd& rate_free_warm = lin.warm_stage_rate_free[static_cast<std::size_t>(stage)];
    if (columns == Columns::origin)
        x = lin.warm_split.rows() == dofs && lin.warm_split.cols() == b.cols() ? lin.warm_split
                                                                               : Eigen::MatrixXd::Zero(dofs, b.cols());
    else if (columns == Columns::rate_free && rate_free_warm.rows() == dofs)
        x = rate_free_warm;
    else if (columns == Columns::rate_free) {
        x = Eigen::MatrixXd::Zero(dofs, 2);
        if (stage_warm.size() == dofs) x.col(0) = stage_warm;
    } else if (stage_warm.size() == dofs)
        x = stage_warm;
    else
        x = lin.warm_total.size() == dofs ? Eigen::MatrixXd(lin.warm_total) : Eigen::MatrixXd::Zero(dofs, 1);
    auto t0 = std::chrono::steady_clock::now();
    const double solve_before = lin.seconds_solve;
    jacobi_now_ = jacobi;
    copy_blocks(lin);   // both preconditioners iterate with the block mat-vec (no zero blocks)
    blocks_current_ = true;
    if (jacobi) {
        if (switch_by_cost()) {
            const int d = lin.dofs_per_particle;
            lin.switch_limit = switch_limit(static_cast<double>(b.rows() / d), d, static_cast<double>(blocks_.live_blocks()),
                                            lin.factor_flops, lin.factor_entries, options_.implicit_springs, uses_incomplete());
        }
        const auto tp = std::chrono::steady_clock::now();
        if (uses_incomplete())
            prepare_incomplete(lin);
        else
            jacobi_.compute(lin);
        lin.seconds_solve += since(tp);   // building the preconditioner counts with applying it
    }
    const int iterations = solve_pcg(world, b, x);
    lin.seconds_pcg += since(t0) - (lin.seconds_solve - solve_before);   // preconditioner counted apart
    lin.pcg_solves += 1;
    if (iterations < 0) {
        lin.pcg_fallbacks += 1;
        lin.pcg_iterations += static_cast<std::uint64_t>(iteration_limit(lin));
        solve_direct(world, b, x);   // automatic: the factor it leaves serves the next solves
        return;
    }
    lin.pcg_iterations += static_cast<std::uint64_t>(iterations);
    lin.last_iterations = iterations;
    lin.refactor_next = !jacobi && iterations > options_.refactor_iterations;
}

void Solve::solve(components::World& world, Columns columns, int stage)
{
    auto t0 = std::chrono::steady_clock::now();
    auto& lin = world.linear;
    const double analyse_before = lin.seconds_analyse;
    if (built_version_ != lin.pattern_version || lin.pair_rank.size() != world.pairs.size()) factor_current_ = false;
    assemble(world, stage);
    lin.seconds_assemble += since(t0) - (lin.seconds_analyse - analyse_before);   // analysis counted apart

    const Eigen::Index dofs = lin.rhs.rows();
    check_finite(world, lin.rhs, true);
    Eigen::MatrixXd b;
    if (columns == Columns::origin) {
        b = lin.rhs;
    } else if (columns == Columns::rate_free) {
        // The total and the repulsion's part: the rest is their difference.  Solving for the rest
        // directly would need it to the tolerance of the total, which it can exceed by far (the
        // repulsion and the contacts' loads cancel in part): more iterations for the same velocity.
        b.resize(dofs, 2);
        b.col(0) = lin.rhs.rowwise().sum();
        b.col(1) = lin.rhs.col(2);
    } else {
        b = lin.rhs.rowwise().sum();
    }
    // Both columns of a rate-free solve to the tolerance of the total.
    common_norm_ = columns == Columns::rate_free ? b.col(0).norm() : 0.0;
    Eigen::MatrixXd x;
    // block_jacobi always; automatic while no factor of this pattern is kept (none yet, or a
    // neighbour rebuild since); then, and for pcg, the kept factor unless it is due for renewal.
    jacobi_now_ = false;
    const bool has_factor = factor_current_ && lin.factored_version == lin.pattern_version;
    const bool jacobi = options_.solver == model::Solver::block_jacobi || options_.solver == model::Solver::incomplete_cholesky ||
                        (options_.solver == model::Solver::automatic && !has_factor);
    if (jacobi)
        solve_iteratively(world, b, x, columns, stage, true);
    else if (keeps_factor() && factor_current_ && !lin.refactor_next)
        solve_iteratively(world, b, x, columns, stage, false);
    else
        solve_direct(world, b, x);
    lin.last_residual = columns == Columns::rate_free ? relative_residual(lin, b.col(0), x.col(0))
                                                      : relative_residual(lin, b, x);

    if (columns == Columns::origin) {
        lin.solution = x;
        lin.warm_split = x;
    } else if (columns == Columns::rate_free) {
        lin.solution.setZero(dofs, this->columns());
        lin.solution.col(0) = x.col(0) - x.col(1);
        lin.solution.col(2) = x.col(1);
    } else {
        lin.solution.setZero(dofs, this->columns());
        lin.solution.col(0) = x.col(0);
    }
    take_solution(world, stage);
    check_finite(world, lin.warm_total, false);   // throws before any particle moves
}


Eigen::VectorXd symmetric_multiply(const components::Linear& lin, const Eigen::VectorXd& x)
{
    Eigen::VectorXd y = Eigen::VectorXd::Zero(x.size());
    const auto n = static_cast<int>(lin.col_ptr.size() - 1);
    for (int c = 0; c < n; ++c)
        for (int k = lin.col_ptr[static_cast<std::size_t>(c)]; k < lin.col_ptr[static_cast<std::size_t>(c) + 1]; ++k) {
            const int r = lin.row_index[static_cast<std::size_t>(k)];
            const double v = lin.values[static_cast<std::size_t>(k)];
            y[r] += v * x[c];
            if (r != c) y[c] += v * x[r];
        }
    return y;
}

Eigen::MatrixXd dense_matrix(const components::Linear& lin)
{
    const auto n = static_cast<Eigen::Index>(lin.col_ptr.size() - 1);
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index c = 0; c < n; ++c)
        for (int k = lin.col_ptr[static_cast<std::size_t>(c)]; k < lin.col_ptr[static_cast<std::size_t>(c) + 1]; ++k) {
            const int r = lin.row_index[static_cast<std::size_t>(k)];
            m(r, c) = lin.values[static_cast<std::size_t>(k)];
            m(c, r) = lin.values[static_cast<std::size_t>(k)];
        }
    return m;
}

bool set_blas_threads(int threads)
{
    using SetThreads = void (*)(int);
    auto fn = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    if (!fn) return false;
    fn(threads);
    return true;
}

}  // namespace systems
