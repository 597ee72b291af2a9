#include "systems/pair_update.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/model/pair_range.hpp"
#include "systems/shared/pair_loop.hpp"
#include "systems/shared/slip_velocity.hpp"

#include <algorithm>
#include <cmath>

namespace systems {

namespace {

using Vec3 = Eigen::Vector3d;

}  // namespace

void PairUpdate::operator()(components::World& world) const
{
    auto& pairs = world.pairs;
    const auto& particles = world.particles;
    const auto& start = world.integrator;
    const auto& flow = world.flow;
    const auto& cell = world.cell;
    const double dt = start.dt_pending;
    const std::size_t n_pairs = pairs.size();
    const double critical_force = law.critical_load / world.control.rate;   // F_CL / F_H at the state's rate
    const double bound = law.tangential_bound / world.control.rate;          // F_t,max / F_H
    const bool critical = model::is_critical_load(law.friction_law);

    const double max_slip = max_over_pairs(n_pairs, [&](std::size_t p) {
        const auto i = pairs.i[p], j = pairs.j[p];
        const auto c = static_cast<Eigen::Index>(p);
        const double ai = particles.radius[i], aj = particles.radius[j];

        // 1. Spring advance with the stage's slip velocity.
        double slip = 0;   // its speed, for the step's bound
        bool was_contact = false;
        Vec3 xi = Vec3::Zero(), base = Vec3::Zero();   // the spring after and before the advance
        double linear_overlap = 0;   // the predictor's overlap linearised from the start (times abar)
        if (stage == PairStage::predictor || stage == PairStage::euler) {
            was_contact = start.contact_start[p] != 0;
            if (was_contact && law.friction) {
                const Vec3 n = start.pair_normal_start.col(c);
                const Vec3 du = flow.grad_u * start.pair_r_start.col(c) +
                                start.velocity_pred.col(j) - start.velocity_pred.col(i);
                const Vec3 v = slip_velocity(n, du, flow.omega_inf + start.omega_pred.col(i),
                                             flow.omega_inf + start.omega_pred.col(j), ai, aj);
                slip = v.norm();
                base = start.xi_start.col(c);
                xi = base + v * dt;
                linear_overlap = ai + aj - start.pair_r_start.col(c).norm() - dt * n.dot(du);
            }
        } else if (stage == PairStage::corrector) {
            was_contact = pairs.contact[p] != 0;
            if (was_contact && law.friction) {
                const Vec3 v = corrector_slip_velocity(world, c, i, j, ai, aj);
                slip = v.norm();
                if (start.contact_start[p]) base = start.xi_start.col(c);
                xi = base + v * dt;
            }
        } else {
            was_contact = pairs.contact[p] != 0;
            xi = pairs.xi.col(c);
        }

        // 2. Geometry at the current positions.
        const auto image = model::minimum_image(cell, particles.position.col(j) - particles.position.col(i));
        const double dist = image.r.norm();
        const Vec3 n = image.r / dist;
        const double abar = 0.5 * (ai + aj);
        const double h = dist / abar - 2.0;
        pairs.r.col(c) = image.r;
        pairs.shift.col(c) = image.shift;
        pairs.normal.col(c) = n;
        pairs.distance[p] = dist;
        pairs.gap[p] = h;

        // 3. Tracked and contact flags; the predictor finds no new pairs.
        bool tracked = dist < model::tracking_range(ai, aj, lub_max_gap);
        if (stage == PairStage::predictor) tracked = tracked && start.tracked_start[p];
        const bool contact = law.contacts && tracked && h <= 0.0;
        pairs.tracked[p] = tracked;

        // 4. Spring: new contacts start at zero; continuing ones are projected on the
        //    new tangent plane, then the Coulomb law rescales a sliding spring.  Under the
        //    critical-load law a contact at or below F_CL is frictionless: no spring, and
        //    counted with the sliding ones (no tangential stiffness in the solve).
        // The predictor decides stick or slip with the normal force linearised from the step's
        // start, as its solve saw it: at the predicted positions the chord's O(dt^2) opening of a
        // turning pair, times a stiff spring, would make a sticking spring slide.  A sliding
        // spring's length still follows the predicted positions' force, which the corrector's
        // trapezoidal weight needs for its second order.
        std::uint8_t sliding = 0;
        const double fn = law.kn * abar * abar * (-h);
        const bool linear = stage == PairStage::predictor && was_contact && law.friction;
        const double fn_test = linear ? std::max(0.0, law.kn * abar * linear_overlap) : fn;
        if (!contact || !law.friction) {
            xi.setZero();
        } else if (critical && fn <= critical_force) {
            xi.setZero();
            sliding = 1;
        } else if (!was_contact) {
            xi.setZero();
        } else if (stage == PairStage::refresh) {
            sliding = pairs.sliding[p];
        } else {
            xi -= xi.dot(n) * n;
            const double ft = law.kt * abar * xi.norm();
            const bool was_sliding = start.sliding_start[p] != 0;
            const double limit =
                law.tangential_limit(was_sliding ? law.mu_dynamic : law.mu_static, fn_test, critical_force, bound);
            const double sliding_limit = law.tangential_limit(law.mu_dynamic, fn, critical_force, bound);
            if (ft > limit && law.restick_on_reversal && was_sliding && (xi - base).dot(base) < 0) {
                // The slip turned against the sliding spring: it sticks at the cone's edge and
                // the next solve, with the spring's stiffness, decides whether it holds.
                xi = base - base.dot(n) * n;
                const double f0 = law.kt * abar * xi.norm();
                if (f0 > sliding_limit) xi *= sliding_limit / f0;
            } else if (ft > limit) {
                sliding = 1;
                xi *= (ft > 0 ? sliding_limit / ft : 0.0);
            }
        }
        pairs.contact[p] = contact;
        pairs.sliding[p] = sliding;
        pairs.xi.col(c) = xi;
        return slip;
    });
    if (stage != PairStage::refresh) pairs.max_slip_speed = max_slip;
}

}  // namespace systems
