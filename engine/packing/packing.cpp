// packing.cpp: random overlap-free packings of mono- and bidisperse spheres (physics.md 12).
// Random centres in the final box, then a FIRE minimisation (Bitzek et al. 2006, with the
// FIRE 2.0 step of Guenole et al. 2020) of harmonic overlaps between slightly inflated spheres
// until no true surfaces touch.  Deterministic: mt19937_64 with our own uniform mapping, and
// every parallel loop writes one particle's data; sums run serially in index order.
#include "engine/packing/packing.hpp"

#include "engine/model/box_cell_list.hpp"
#include "engine/model/error.hpp"
#include "engine/model/number_text.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace packing {
namespace {

constexpr int generator_version = 2;
constexpr double inflation = 1e-3;      // radii inflated by this fraction while relaxing
constexpr double max_step = 0.05;       // displacement cap per FIRE step (a)
constexpr double skin_default = 0.4;    // Verlet skin of the relaxation (a)
constexpr long max_fire_steps = 200'000;  // deterministic budget (not a wall-clock limit)

std::string fmt(double v, int digits = 6)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string aspect_text(const std::array<double, 3>& a, const char* sep)
{
    return fmt(a[0]) + sep + fmt(a[1]) + sep + fmt(a[2]);
}

// Uniform double in [0, 1) from the top 53 bits: identical on every standard library.
double uniform01(std::mt19937_64& rng)
{
    return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Box edges with Lx:Ly:Lz = aspect and Lx*Ly*Lz = volume.
std::array<double, 3> edges_for(const std::array<double, 3>& aspect, double volume)
{
    const double scale = std::cbrt(volume / (aspect[0] * aspect[1] * aspect[2]));
    return {aspect[0] * scale, aspect[1] * scale, aspect[2] * scale};
}

double relaxation_skin(double thinnest, double a_big)
{
    return std::min(skin_default, 0.99 * (thinnest / 2 - 2 * a_big));
}

void validate(const io::GeneratorSpec& s, double interaction_range)
{
    auto bad = [](const std::string& what) { throw model::Error("particle generator: " + what); };
    if (s.n < 2) bad("n = " + std::to_string(s.n) + " is out of range; expected n >= 2");
    if (!(s.phi > 0 && s.phi < 0.74))
        bad("phi = " + model::shortest_text(s.phi) + " is out of range; expected 0 < phi < 0.74");
    if (!(s.size_ratio >= 1) || !std::isfinite(s.size_ratio))
        bad("size_ratio = " + model::shortest_text(s.size_ratio) + " is out of range; expected size_ratio >= 1");
    if (!(s.large_volume_fraction >= 0 && s.large_volume_fraction <= 1))
        bad("large_volume_fraction = " + model::shortest_text(s.large_volume_fraction) +
            " is out of range; expected 0 <= large_volume_fraction <= 1");
    for (double a : s.aspect)
        if (!(a > 0) || !std::isfinite(a))
            bad("aspect = " + aspect_text(s.aspect, ":") + " is out of range; expected entries > 0");
    if (!(interaction_range >= 0) || !std::isfinite(interaction_range))
        bad("interaction range = " + model::shortest_text(interaction_range) + " is out of range; expected >= 0");
}

// The aspect that works: raise the thin entries to a common value c on a grid of round numbers
// until every edge reaches 2 r_c (the thinnest edge grows monotonically with c, and c = max
// entry is the cube); empty when even the cube is too thin.
std::optional<std::array<double, 3>> raised_aspect(const io::GeneratorSpec& s, double volume, double interaction_range)
{
    const double need = 2.0 * interaction_range;
    if (std::cbrt(volume) < need) return std::nullopt;
    const double a_min = *std::min_element(s.aspect.begin(), s.aspect.end());
    const double a_max = *std::max_element(s.aspect.begin(), s.aspect.end());
    const double step = std::pow(10.0, std::floor(std::log10(a_min)));
    for (long k = std::lround(a_min / step) + 1;; ++k) {
        const double c = std::min(k * step, a_max);
        std::array<double, 3> trial{};
        for (int d = 0; d < 3; ++d) trial[d] = std::max(s.aspect[d], c);
        const auto e = edges_for(trial, volume);
        if (*std::min_element(e.begin(), e.end()) >= need || c >= a_max) return trial;
    }
}

std::string thin_box_text(const io::GeneratorSpec& s, const std::array<double, 3>& edges, double interaction_range)
{
    std::ostringstream msg;
    msg << "box " << fmt(edges[0], 3) << " x " << fmt(edges[1], 3) << " x " << fmt(edges[2], 3)
        << " a (N = " << s.n << ", phi = " << model::shortest_text(s.phi) << ", aspect "
        << aspect_text(s.aspect, ":") << ") is thinner than twice the interaction range "
        << fmt(interaction_range, 3) << " a";
    return msg.str();
}

// The thinnest-edge refusal, with an aspect that would work.
[[noreturn]] void refuse_thin_box(const io::GeneratorSpec& s, const std::array<double, 3>& edges,
                                  double volume, double interaction_range)
{
    std::ostringstream msg;
    msg << thin_box_text(s, edges, interaction_range) << "; ";
    const auto best = raised_aspect(s, volume, interaction_range);
    if (!best) {
        const double need = 2.0 * interaction_range, cube_edge = std::cbrt(volume);
        const double n_min = std::ceil(s.n * std::pow(need / cube_edge, 3) * (1 + 1e-12));
        msg << "no aspect helps (even a cube would have edge " << fmt(cube_edge, 3)
            << " a); use more particles, N >= " << static_cast<long long>(n_min);
        throw model::Error(msg.str());
    }
    msg << "use a thicker aspect such as particles.generator.aspect = ["
        << aspect_text(*best, ", ") << "] (suspflow-init --aspect " << aspect_text(*best, ":") << ")";
    throw model::Error(msg.str());
}

// FIRE relaxation of harmonic overlaps in an orthogonal periodic box.  Positions are wrapped
// into the box at each neighbour-list rebuild.
class Relaxation {
public:
    Relaxation(std::array<double, 3> box, std::vector<double> radius, double skin)
        : box_(box), radius_(std::move(radius)), skin_(skin), n_(radius_.size())
    {
        x_.assign(3 * n_, 0.0);
        v_.assign(3 * n_, 0.0);
        f_.assign(3 * n_, 0.0);
        worst_.assign(n_, 0.0);
        a_max_ = *std::max_element(radius_.begin(), radius_.end());
    }

    std::vector<double>& positions() { return x_; }

    // Minimises until every pair satisfies overlap / (a_i + a_j) <= tolerance (inflated
    // radii); returns false when the step budget runs out or progress stalls first.
    bool relax(double tolerance, long budget)
    {
        build_neighbours();
        compute_forces();
        double dt = dt_start, alpha = alpha_start;
        long positive = 0;
        double checkpoint = max_excess();
        for (steps_ = 0; steps_ < budget; ++steps_) {
            const double excess = max_excess();
            if (excess <= tolerance) return true;

            // A jammed packing keeps finite overlaps forever: give up once progress stalls.
            if (steps_ > 0 && steps_ % stall_window == 0) {
                if (excess > 0.95 * checkpoint) return false;
                checkpoint = excess;
            }

            // FIRE: accelerate while the power is positive, stop and back off when it is not.
            double power = 0;
            for (std::size_t k = 0; k < 3 * n_; ++k) power += f_[k] * v_[k];
            if (power > 0) {
                if (++positive > n_delay) {
                    dt = std::min(dt * f_inc, dt_max);
                    alpha *= f_alpha;
                }
            } else {
                positive = 0;
                dt = std::max(dt * f_dec, dt_min);
                alpha = alpha_start;
                for (std::size_t k = 0; k < 3 * n_; ++k) {
                    x_[k] -= 0.5 * dt * v_[k];
                    v_[k] = 0;
                }
            }

            // Semi-implicit Euler, then mix the velocity towards the force direction.
            for (std::size_t k = 0; k < 3 * n_; ++k) v_[k] += dt * f_[k];
            double vv = 0, ff = 0;
            for (std::size_t k = 0; k < 3 * n_; ++k) {
                vv += v_[k] * v_[k];
                ff += f_[k] * f_[k];
            }
            const double mix = ff > 0 ? alpha * std::sqrt(vv / ff) : 0.0;
            for (std::size_t k = 0; k < 3 * n_; ++k) v_[k] = (1 - alpha) * v_[k] + mix * f_[k];

            // Move, capping each particle's displacement so no pair can cross the skin unseen.
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 256), [&](const auto& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) {
                    double* v = &v_[3 * i];
                    const double len = dt * std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                    const double scale = len > max_step ? max_step / len : 1.0;
                    for (int d = 0; d < 3; ++d) {
                        v[d] *= scale;
                        x_[3 * i + d] += dt * v[d];
                    }
                }
            });

            if (needs_rebuild()) build_neighbours();
            compute_forces();
        }
        return max_excess() <= tolerance;
    }

    long steps() const { return steps_; }
    double max_excess() const { return *std::max_element(worst_.begin(), worst_.end()); }

private:
    static constexpr double dt_start = 0.05, dt_max = 0.5, dt_min = 1e-3;
    static constexpr double f_inc = 1.1, f_dec = 0.5, alpha_start = 0.1, f_alpha = 0.99;
    static constexpr long n_delay = 5;
    static constexpr long stall_window = 10'000;

    // Positions are wrapped at each rebuild and move less than the skin between rebuilds,
    // so one conditional shift gives the minimum image of any pair in range.
    double min_image(double d, int axis) const
    {
        if (d > 0.5 * box_[axis]) return d - box_[axis];
        if (d < -0.5 * box_[axis]) return d + box_[axis];
        return d;
    }

    // Full neighbour lists (both directions) from a cell list, in a fixed order: cells in
    // lexicographic order, particles by index within a cell.  Two passes: count, then fill.
    void build_neighbours()
    {
        const double cutoff = 2.0 * a_max_ + skin_;
        // Wrap into the box first: the cells bin wrapped coordinates (Binning::clamped).
        for (std::size_t i = 0; i < n_; ++i)
            for (int d = 0; d < 3; ++d) {
                double& w = x_[3 * i + d];
                w -= box_[d] * std::floor(w / box_[d]);
            }
        const model::BoxCellList cells(box_, x_, cutoff, model::Binning::clamped);

        auto visit = [&](std::size_t i, auto&& take) {
            cells.for_each_candidate(i, [&](std::size_t j) {
                if (j == i) return;
                double r2 = 0;
                for (int d = 0; d < 3; ++d) {
                    const double dx = min_image(x_[3 * j + d] - x_[3 * i + d], d);
                    r2 += dx * dx;
                }
                const double reach = radius_[i] + radius_[j] + skin_;
                if (r2 < reach * reach) take(j);
            });
        };

        std::vector<std::size_t> count(n_ + 1, 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 64), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                std::size_t c = 0;
                visit(i, [&](std::size_t) { ++c; });
                count[i + 1] = c;
            }
        });
        for (std::size_t i = 0; i < n_; ++i) count[i + 1] += count[i];
        nbr_start_ = count;
        nbr_.assign(nbr_start_[n_], 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 64), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                std::size_t k = nbr_start_[i];
                visit(i, [&](std::size_t j) { nbr_[k++] = static_cast<std::uint32_t>(j); });
            }
        });
        x_built_ = x_;
    }

    // Rebuild once some particle may have moved half the skin since the last build.
    bool needs_rebuild() const
    {
        double worst = 0;
        for (std::size_t i = 0; i < n_; ++i) {
            double d2 = 0;
            for (int d = 0; d < 3; ++d) {
                const double dx = x_[3 * i + d] - x_built_[3 * i + d];
                d2 += dx * dx;
            }
            worst = std::max(worst, d2);
        }
        return 4.0 * worst > skin_ * skin_;
    }

    // Harmonic repulsion f = overlap along the line of centres, gathered per particle in
    // neighbour-list order; also the worst overlap / (a_i + a_j) of each particle.
    void compute_forces()
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_, 64), [&](const auto& r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                double fx = 0, fy = 0, fz = 0, worst = -1;
                for (std::size_t k = nbr_start_[i]; k < nbr_start_[i + 1]; ++k) {
                    const std::size_t j = nbr_[k];
                    const double dx = min_image(x_[3 * j] - x_[3 * i], 0);
                    const double dy = min_image(x_[3 * j + 1] - x_[3 * i + 1], 1);
                    const double dz = min_image(x_[3 * j + 2] - x_[3 * i + 2], 2);
                    const double r2 = dx * dx + dy * dy + dz * dz;
                    const double contact = radius_[i] + radius_[j];
                    if (r2 >= contact * contact) continue;
                    const double dist = std::sqrt(r2);
                    const double overlap = contact - dist;
                    worst = std::max(worst, overlap / contact);
                    if (dist > 0) {
                        const double s = overlap / dist;
                        fx -= s * dx;
                        fy -= s * dy;
                        fz -= s * dz;
                    } else {
                        // Coincident centres: separate along x, the lower index going left.
                        fx += (i < j ? -overlap : overlap);
                    }
                }
                f_[3 * i] = fx;
                f_[3 * i + 1] = fy;
                f_[3 * i + 2] = fz;
                worst_[i] = worst;
            }
        });
    }

    std::array<double, 3> box_;
    std::vector<double> radius_;
    double skin_;
    std::size_t n_;
    double a_max_ = 1;
    std::vector<double> x_, v_, f_, worst_, x_built_;
    std::vector<std::size_t> nbr_start_;
    std::vector<std::uint32_t> nbr_;
    long steps_ = 0;
};

}  // namespace

SpeciesCounts species_counts(const io::GeneratorSpec& spec)
{
    validate(spec, 0.0);
    const double beta = spec.size_ratio;
    SpeciesCounts counts{spec.n, 0};
    if (beta != 1.0) {
        const double b3 = beta * beta * beta, x = spec.large_volume_fraction;
        counts.small = static_cast<int>(std::llround(spec.n * b3 * (1 - x) / (b3 * (1 - x) + x)));
        counts.large = spec.n - counts.small;
    }
    if (counts.small == 0)
        throw model::Error("particle generator: large_volume_fraction = " +
                    model::shortest_text(spec.large_volume_fraction) + " leaves no small particles (N = " +
                    std::to_string(spec.n) + ", size ratio " + model::shortest_text(beta) +
                    "); lengths are in units of the small radius, so expected at least one");
    return counts;
}

std::optional<std::string> thicken_thin_box(io::GeneratorSpec& spec, double interaction_range)
{
    validate(spec, interaction_range);
    const auto edges = packing_box(spec);
    if (*std::min_element(edges.begin(), edges.end()) >= 2.0 * interaction_range) return std::nullopt;
    const auto best = raised_aspect(spec, edges[0] * edges[1] * edges[2], interaction_range);
    if (!best) return std::nullopt;   // the check refuses it, naming the N that would do
    const std::string note = thin_box_text(spec, edges, interaction_range) + "; using aspect " +
                             aspect_text(*best, ":") + " instead";
    spec.aspect = *best;
    return note;
}

std::array<double, 3> packing_box(const io::GeneratorSpec& spec)
{
    const auto counts = species_counts(spec);
    const double b3 = spec.size_ratio * spec.size_ratio * spec.size_ratio;
    const double solid = 4.0 / 3.0 * std::numbers::pi * (counts.small + counts.large * b3);
    return edges_for(spec.aspect, solid / spec.phi);
}

void check_generator(const io::GeneratorSpec& spec, double interaction_range)
{
    validate(spec, interaction_range);
    const auto edges = packing_box(spec);
    const double volume = edges[0] * edges[1] * edges[2];
    const double thinnest = *std::min_element(edges.begin(), edges.end());
    if (thinnest < 2.0 * interaction_range) refuse_thin_box(spec, edges, volume, interaction_range);

    // The relaxation needs a unique nearest image within its neighbour range.
    const double a_big = (spec.size_ratio == 1.0 ? 1.0 : spec.size_ratio) * (1 + inflation);
    if (!(relaxation_skin(thinnest, a_big) >= 0.05))
        throw model::Error("particle generator: box " + fmt(edges[0], 3) + " x " + fmt(edges[1], 3) +
                    " x " + fmt(edges[2], 3) + " a is too small to generate in; expected every "
                    "edge >= " + fmt(4 * a_big + 0.1, 3) + " a (more particles or a thicker aspect)");
}

io::Configuration generate_packing(const io::GeneratorSpec& spec, double interaction_range)
{
    check_generator(spec, interaction_range);
    const int n = spec.n;
    const double beta = spec.size_ratio;
    const bool mono = beta == 1.0;
    const auto [n1, n2] = species_counts(spec);

    // The first N1 particles are small (radius 1), the rest large.
    std::vector<double> radius(static_cast<std::size_t>(n), 1.0);
    for (int i = n1; i < n; ++i) radius[static_cast<std::size_t>(i)] = beta;
    const auto edges = packing_box(spec);
    const double thinnest = *std::min_element(edges.begin(), edges.end());
    const double a_big = (mono ? 1.0 : beta) * (1 + inflation);
    const double skin = relaxation_skin(thinnest, a_big);

    // Random centres in the box, then relax the overlaps of slightly inflated spheres until
    // the true surfaces keep a gap of at least inflation * (a_i + a_j) / 2.
    std::vector<double> inflated(radius);
    for (double& a : inflated) a *= 1 + inflation;
    Relaxation relax(edges, std::move(inflated), skin);
    std::mt19937_64 rng(spec.seed);
    auto& x = relax.positions();
    for (int i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) x[3 * static_cast<std::size_t>(i) + d] = edges[d] * uniform01(rng);
    const double tolerance = 0.5 * inflation / (1 + inflation);
    if (!relax.relax(tolerance, max_fire_steps))
        throw model::Error("particle generator: no overlap-free packing of N = " + std::to_string(n) +
                    " at phi = " + model::shortest_text(spec.phi) + " (size ratio " + model::shortest_text(beta) +
                    ") after " + std::to_string(relax.steps()) + " relaxation steps (overlaps of about " +
                    fmt(relax.max_excess() * 2, 3) + " a remain); random packings jam near "
                    "phi = 0.64-0.65, so expected a lower phi");

    // Wrap into [0, L); a tiny negative coordinate can round to L itself, which maps to 0.
    std::vector<std::array<double, 3>> wrapped(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
        for (int d = 0; d < 3; ++d) {
            const double L = edges[d];
            double w = x[3 * static_cast<std::size_t>(i) + d];
            w -= L * std::floor(w / L);
            if (w >= L || w < 0) w = 0;
            wrapped[static_cast<std::size_t>(i)][static_cast<std::size_t>(d)] = w;
        }
    // The small particles first, then the large, each by ascending y (the gradient and
    // compression axis, which neither flow mixes fast): particles near in the list are near in
    // space, so the pair and particle loops read memory in order (1.12x faster steps at
    // N = 2000, docs/performance.md, "Threads").
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    const auto by_y = [&](int a, int b) { return wrapped[static_cast<std::size_t>(a)][1] < wrapped[static_cast<std::size_t>(b)][1]; };
    std::stable_sort(order.begin(), order.begin() + n1, by_y);
    std::stable_sort(order.begin() + n1, order.end(), by_y);
    io::Configuration config;
    config.lx = edges[0];
    config.ly = edges[1];
    config.lz = edges[2];
    config.position.resize(3, n);
    config.radius.resize(n);
    for (int q = 0; q < n; ++q) {
        const auto i = static_cast<std::size_t>(order[static_cast<std::size_t>(q)]);
        for (int d = 0; d < 3; ++d) config.position(d, q) = wrapped[i][static_cast<std::size_t>(d)];
        config.radius(q) = radius[i];
    }

    const double overlap = io::max_surface_overlap(config);
    config.comments = {
        "suspflow random packing, generator version " + std::to_string(generator_version) +
            " (FIRE relaxation of harmonic overlaps, radii inflated by " + fmt(inflation) +
            " while relaxing)",
        "N = " + std::to_string(n) + ", N1 = " + std::to_string(n1) + " (radius 1), N2 = " +
            std::to_string(n2) + " (radius " + model::shortest_text(beta) + "), phi = " + model::shortest_text(spec.phi) +
            ", size ratio = " + model::shortest_text(beta) + ", large volume fraction = " +
            model::shortest_text(spec.large_volume_fraction),
        "aspect = " + aspect_text(spec.aspect, ":") + ", seed = " + std::to_string(spec.seed) +
            ", relaxation steps = " + std::to_string(relax.steps()),
        "max surface overlap = " + fmt(overlap, 3) +
            " a (negative: no overlap; then minus the smallest surface gap)",
        "axes: x flow/extension, y gradient/compression, z vorticity/neutral; lengths in units of a",
        "line after the comments: Lx Ly Lz; then one line per particle: x y z radius",
    };
    return config;
}

}  // namespace packing
