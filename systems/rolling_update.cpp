#include "systems/rolling_update.hpp"

#include "systems/shared/pair_loop.hpp"
#include "systems/shared/rolling_stiffness.hpp"

#include <algorithm>
#include <numeric>

namespace systems {

namespace {

using Vec3 = Eigen::Vector3d;

std::uint64_t key_of(std::int32_t i, std::int32_t j)
{
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) | static_cast<std::uint32_t>(j);
}

// The springs onto the keys of the current list; pairs new to it start at zero.
void carry(components::Rolling& rs, const components::Pairs& pairs)
{
    const std::size_t m = rs.key.size();
    std::vector<std::size_t> order(m);
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (!std::is_sorted(rs.key.begin(), rs.key.end()))
        std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return rs.key[x] < rs.key[y]; });
    components::Rolling next;
    next.resize(pairs.size());
    std::size_t k = 0;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        next.key[p] = key_of(pairs.i[p], pairs.j[p]);
        // The new list is sorted by key too, so one merge finds every match.
        while (k < m && rs.key[order[k]] < next.key[p]) ++k;
        if (k < m && rs.key[order[k]] == next.key[p]) {
            const std::size_t o = order[k];
            next.roll.col(static_cast<Eigen::Index>(p)) = rs.roll.col(static_cast<Eigen::Index>(o));
            next.twist[p] = rs.twist[o];
            next.rolling_at_limit[p] = rs.rolling_at_limit[o];
            next.twisting_at_limit[p] = rs.twisting_at_limit[o];
        }
    }
    const bool sorted = std::is_sorted(next.key.begin(), next.key.end());
    if (!sorted) {   // a list out of key order: match by search instead
        for (std::size_t p = 0; p < pairs.size(); ++p) {
            const auto it = std::lower_bound(order.begin(), order.end(), next.key[p],
                                             [&](std::size_t o, std::uint64_t key) { return rs.key[o] < key; });
            const bool found = it != order.end() && rs.key[*it] == next.key[p];
            const auto c = static_cast<Eigen::Index>(p);
            next.roll.col(c) = found ? Vec3(rs.roll.col(static_cast<Eigen::Index>(*it))) : Vec3::Zero();
            next.twist[p] = found ? rs.twist[*it] : 0.0;
            next.rolling_at_limit[p] = found ? rs.rolling_at_limit[*it] : 0;
            next.twisting_at_limit[p] = found ? rs.twisting_at_limit[*it] : 0;
        }
    }
    rs.roll.swap(next.roll);
    rs.twist.swap(next.twist);
    rs.rolling_at_limit.swap(next.rolling_at_limit);
    rs.twisting_at_limit.swap(next.twisting_at_limit);
    rs.key.swap(next.key);
}

}  // namespace

void RollingUpdate::operator()(components::World& world) const
{
    using namespace rolling_stiffness;
    auto& rs = world.rolling;
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    const auto& start = world.integrator;
    const auto& particles = world.particles;
    const auto& flow = world.flow;
    const std::size_t n_pairs = pairs.size();
    if (rs.key.size() != n_pairs || rs.list_rebuilds != world.neighbours.rebuilds) carry(rs, pairs);
    rs.list_rebuilds = world.neighbours.rebuilds;

    const bool first = stage == PairStage::predictor || stage == PairStage::euler;
    if (first) {
        rs.roll_start = rs.roll;
        rs.twist_start = rs.twist;
        rs.contact_first = pairs.contact;
    }
    const double dt = start.dt_pending;
    const model::RollingLaw& rl = law.rolling;

    for_each_pair(n_pairs, [&](std::size_t p) {
        const auto c = static_cast<Eigen::Index>(p);
        Vec3 roll = rs.roll.col(c);
        double twist = rs.twist[p];
        bool was_contact = true;
        bool linear = false;          // the predictor: its normal force linearised from the start
        double linear_overlap = 0;
        const auto i = pairs.i[p], j = pairs.j[p];
        const double ai = radius[i], aj = radius[j];
        const double arm = model::rolling_arm(ai, aj);
        if (first) {
            was_contact = start.contact_start[p] != 0;
            if (was_contact) {
                const Vec3 n = start.pair_normal_start.col(c);
                const Vec3 oi = start.omega_pred.col(i), oj = start.omega_pred.col(j);
                roll = rs.roll_start.col(c) + dt * rolling_velocity(arm, n, oi, oj);
                twist = rs.twist_start[p] + dt * twisting_velocity(arm, n, oi, oj);
                const Vec3 du = flow.grad_u * start.pair_r_start.col(c) + start.velocity_pred.col(j) -
                                start.velocity_pred.col(i);
                linear = true;
                linear_overlap = ai + aj - start.pair_r_start.col(c).norm() - dt * n.dot(du);
            }
        } else if (stage == PairStage::corrector) {
            was_contact = rs.contact_first.size() == n_pairs && rs.contact_first[p] != 0;
            if (was_contact) {
                const Vec3 n = pairs.normal.col(c);
                const Vec3 oi = 0.5 * (start.omega_pred.col(i) + particles.omega_na.col(i));
                const Vec3 oj = 0.5 * (start.omega_pred.col(j) + particles.omega_na.col(j));
                const bool continuing = start.contact_start[p] != 0;
                roll = (continuing ? Vec3(rs.roll_start.col(c)) : Vec3::Zero()) + dt * rolling_velocity(arm, n, oi, oj);
                twist = (continuing ? rs.twist_start[p] : 0.0) + dt * twisting_velocity(arm, n, oi, oj);
            }
        }
        std::uint8_t roll_held = stage == PairStage::refresh ? rs.rolling_at_limit[p] : 0;
        std::uint8_t twist_held = stage == PairStage::refresh ? rs.twisting_at_limit[p] : 0;
        if (!pairs.contact[p] || !was_contact) {
            roll.setZero();
            twist = 0;
            roll_held = twist_held = 0;
        } else if (stage != PairStage::refresh) {
            const Vec3 n = pairs.normal.col(c);
            roll -= roll.dot(n) * n;
            const double abar = 0.5 * (ai + aj);
            // As the sliding spring's test: the predictor's normal force linearised from the start.
            const double fn = linear ? std::max(0.0, law.kn * abar * linear_overlap)
                                                     : law.kn * abar * abar * (-pairs.gap[p]);
            const double roll_limit = rl.mu_rolling * fn, twist_limit = rl.mu_twisting * fn;
            if (!rl.rolling()) roll.setZero();   // only the resistance the scene asks for has a spring
            if (!rl.twisting()) twist = 0;
            const double fr = rl.kr * abar * roll.norm(), fw = rl.kw * abar * std::abs(twist);
            if (fr > roll_limit) {
                roll *= fr > 0 ? roll_limit / fr : 0.0;
                roll_held = 1;
            }
            if (fw > twist_limit) {
                twist *= fw > 0 ? twist_limit / fw : 0.0;
                twist_held = 1;
            }
        }
        rs.roll.col(c) = roll;
        rs.twist[p] = twist;
        rs.rolling_at_limit[p] = roll_held;
        rs.twisting_at_limit[p] = twist_held;
    });
}

}  // namespace systems
