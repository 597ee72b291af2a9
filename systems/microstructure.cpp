#include "systems/microstructure.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/runtime/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace systems {

namespace {

using Vec3 = Eigen::Vector3d;

struct Histograms {
    std::vector<std::uint64_t> lab, principal;
    Histograms& operator+=(const Histograms& o)
    {
        for (std::size_t k = 0; k < lab.size(); ++k) lab[k] += o.lab[k];
        for (std::size_t k = 0; k < principal.size(); ++k) principal[k] += o.principal[k];
        return *this;
    }
};

// Bin of (r1, r2) in a grid of nb x nb bins over [-range, range]^2, or -1 outside.
long bin_of(double r1, double r2, double range, double bin, int nb)
{
    if (std::abs(r1) > range || std::abs(r2) > range) return -1;
    const int c = std::clamp(static_cast<int>(std::floor((r1 + range) / bin)), 0, nb - 1);
    const int r = std::clamp(static_cast<int>(std::floor((r2 + range) / bin)), 0, nb - 1);
    return static_cast<long>(r) * nb + c;
}

}  // namespace

void accumulate_pair_distribution(const components::Particles& particles, const components::Cell& cell,
                                  const components::Flow& flow, components::Microstructure& m)
{
    const int nb = m.bins_per_axis();
    const auto cells = static_cast<std::size_t>(nb) * static_cast<std::size_t>(nb);
    if (m.lab.size() != cells) m.lab.assign(cells, 0);
    if (m.principal.size() != cells) m.principal.assign(cells, 0);
    const std::size_t n = particles.size();

    // In-plane lattice vectors (the cells deform in the x-y plane; L3 = lz e_z) and how many
    // images of each in-plane direction can reach the window |r1|, |r2| <= range.
    const Vec3 l1 = cell.basis.col(0), l2 = cell.basis.col(1);
    const double area = std::abs(l1.x() * l2.y() - l1.y() * l2.x());
    const double reach = m.range * std::numbers::sqrt2;
    const int m1 = static_cast<int>(std::ceil(reach * l2.norm() / area)) + 1;
    const int m2 = static_cast<int>(std::ceil(reach * l1.norm() / area)) + 1;
    const Vec3 d1 = flow.d1, d2 = flow.d2;

    const Histograms zero{std::vector<std::uint64_t>(cells, 0), std::vector<std::uint64_t>(cells, 0)};
    const Histograms sum = runtime::deterministic_sum(n, zero, [&](std::size_t i, Histograms& h) {
        const Vec3 xi = particles.position.col(static_cast<Eigen::Index>(i));
        for (std::size_t j = 0; j < n; ++j) {
            if (j == i) continue;
            Vec3 d = particles.position.col(static_cast<Eigen::Index>(j)) - xi;
            d.z() -= cell.lz * std::round(d.z() / cell.lz);
            if (std::abs(d.z()) >= m.slice) continue;
            // Reduce in-plane to the fundamental parallelogram, then visit nearby images.
            Vec3 f = cell.basis_inverse * d;
            const Vec3 base = d - std::round(f.x()) * l1 - std::round(f.y()) * l2;
            for (int a = -m1; a <= m1; ++a)
                for (int b = -m2; b <= m2; ++b) {
                    const Vec3 r = base + a * l1 + b * l2;
                    const long kl = bin_of(r.x(), r.y(), m.range, m.bin, nb);
                    if (kl >= 0) ++h.lab[static_cast<std::size_t>(kl)];
                    const long kp = bin_of(r.dot(d1), r.dot(d2), m.range, m.bin, nb);
                    if (kp >= 0) ++h.principal[static_cast<std::size_t>(kp)];
                }
        }
    }, std::max<std::size_t>(1, (n + 3) / 4));   // integer counts: any split gives the same sums; few histograms
    for (std::size_t k = 0; k < cells; ++k) {
        m.lab[k] += sum.lab[k];
        m.principal[k] += sum.principal[k];
    }
    m.frames += 1;
    m.density_sum += static_cast<double>(n) * static_cast<double>(n) / cell.volume();
    m.particles_sum += static_cast<double>(n);
}

void accumulate_contact_angles(const components::Pairs& pairs, const Eigen::VectorXd& radius,
                               const components::Flow& flow, components::Microstructure& m)
{
    const auto bins = static_cast<std::size_t>(m.angle_bins);
    if (m.angles.size() != bins) m.angles.assign(bins, 0);
    const double width = 2.0 * std::numbers::pi / m.angle_bins;
    auto add = [&](double theta) {
        // theta in (-pi, pi]: bin k covers (-pi + k w, -pi + (k + 1) w].
        const auto k = static_cast<long>(std::ceil((theta + std::numbers::pi) / width)) - 1;
        ++m.angles[static_cast<std::size_t>(std::clamp<long>(k, 0, static_cast<long>(bins) - 1))];
    };
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const double contact = m.contact_factor * (radius[pairs.i[p]] + radius[pairs.j[p]]);
        if (!(pairs.distance[p] < contact)) continue;
        const Vec3 r = pairs.r.col(static_cast<Eigen::Index>(p));
        const double theta = std::atan2(r.dot(flow.d2), r.dot(flow.d1));
        add(theta);
        add(theta > 0 ? theta - std::numbers::pi : theta + std::numbers::pi);
    }
}

double layer_order(const components::Particles& particles, const components::Cell& cell)
{
    const std::size_t n = particles.size();
    if (n == 0) return 0;
    // Reciprocal vectors k = 2 pi B^-T (h, k, 0): rows of B^-1 are the reciprocal basis.
    const Vec3 g1 = 2.0 * std::numbers::pi * cell.basis_inverse.row(0).transpose();
    const Vec3 g2 = 2.0 * std::numbers::pi * cell.basis_inverse.row(1).transpose();
    const double kmin = 2.0 * std::numbers::pi / 2.5, kmax = 2.0 * std::numbers::pi / 1.5;
    const int hmax = static_cast<int>(std::ceil(kmax * cell.basis.col(0).norm() / (2.0 * std::numbers::pi)));
    const int kmax_index = static_cast<int>(std::ceil(kmax * cell.basis.col(1).norm() / (2.0 * std::numbers::pi)));
    std::vector<Vec3> ks;
    for (int h = 0; h <= hmax; ++h)
        for (int k = -kmax_index; k <= kmax_index; ++k) {
            if (h == 0 && k <= 0) continue;   // one of each pair +-k
            const Vec3 q = h * g1 + k * g2;
            const double len = q.norm();
            if (len >= kmin && len <= kmax) ks.push_back(q);
        }
    struct Max {
        double value = 0;
        Max& operator+=(const Max& o)
        {
            value = std::max(value, o.value);
            return *this;
        }
    };
    const Max best = runtime::deterministic_sum(ks.size(), Max{}, [&](std::size_t q, Max& acc) {
        std::complex<double> s = 0;
        for (std::size_t j = 0; j < n; ++j) s += std::polar(1.0, ks[q].dot(particles.position.col(static_cast<Eigen::Index>(j))));
        acc.value = std::max(acc.value, std::abs(s) / static_cast<double>(n));
    }, 8);
    return best.value;
}

void Observe::operator()(components::World& world, bool accumulate) const
{
    auto& m = world.microstructure;
    m.order = layer_order(world.particles, world.cell);
    if (!accumulate) return;
    accumulate_pair_distribution(world.particles, world.cell, world.flow, m);
    accumulate_contact_angles(world.pairs, world.particles.radius, world.flow, m);
}

}  // namespace systems
