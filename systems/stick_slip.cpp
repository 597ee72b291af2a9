#include "systems/stick_slip.hpp"

#include "engine/model/choices.hpp"
#include "systems/shared/pair_loop.hpp"
#include "systems/shared/slip_velocity.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace systems {

namespace {

using Vec3 = Eigen::Vector3d;

}  // namespace

std::size_t StickSlip::operator()(components::World& world) const
{
    const auto& pairs = world.pairs;
    const auto& particles = world.particles;
    const auto& start = world.integrator;
    const auto& flow = world.flow;
    auto& trial = world.contact_trial;
    const std::size_t n_pairs = pairs.size();
    const bool first = !trial.active;   // the forces so far took the pair state: no direction, no stiffness
    if (!trial.active) {
        trial.sliding = pairs.sliding;
        trial.spring = pairs.xi;
        trial.direction.setZero(3, static_cast<Eigen::Index>(n_pairs));
        trial.stiffness.assign(n_pairs, 0.0);
        trial.touched.assign(n_pairs, 0);
        for (std::size_t p = 0; p < n_pairs; ++p) {   // a sliding spring points along its force
            const auto c = static_cast<Eigen::Index>(p);
            const double length = pairs.xi.col(c).norm();
            if (pairs.sliding[p] && length > 0) trial.direction.col(c) = pairs.xi.col(c) / length;
        }
        trial.active = true;
    }
    if (!law.friction) return 0;
    const double dt = start.dt_pending;
    const double critical_force = law.critical_load / world.control.rate;
    const double bound = law.tangential_bound / world.control.rate;
    const bool critical = model::is_critical_load(law.friction_law);

    // The evaluator returns whether the pair's state changed.
    return count_pairs(n_pairs, [&](std::size_t p) {
        trial.touched[p] = 0;
        if (!pairs.contact[p]) return false;
        const auto i = pairs.i[p], j = pairs.j[p];
        const auto c = static_cast<Eigen::Index>(p);
        const double ai = particles.radius[i], aj = particles.radius[j];
        const double abar = 0.5 * (ai + aj);
        const Vec3 n = pairs.normal.col(c);

        // The trial spring at the step's end, as the stage's pair update advances it, and
        // the part of it the solve's stiffness carries: c Bt (V - V_ref) at the velocities found.
        // The normal spring's force at the step's end is linearised the same way: the stage's
        // force less kn abar times the approach the solve carries.  At the stage's own positions
        // it would miss the chord's O(dt^2) opening of a turning pair, which a stiff spring
        // turns into an O(1) error in the Coulomb limit.
        Vec3 xi, carried;
        double opening;
        bool was_sliding;
        if (!corrector) {
            const Vec3 du = flow.grad_u * pairs.r.col(c) + particles.velocity_na.col(j) - particles.velocity_na.col(i);
            carried = dt * slip_velocity(n, du, flow.omega_inf + particles.omega_na.col(i),
                                flow.omega_inf + particles.omega_na.col(j), ai, aj);
            opening = dt * n.dot(du);
            xi = pairs.xi.col(c) + carried;
            was_sliding = pairs.sliding[p] != 0;
        } else {
            const Vec3 base = start.contact_start[p] ? Vec3(start.xi_start.col(c)) : Vec3::Zero();
            xi = base + dt * corrector_slip_velocity(world, c, i, j, ai, aj);
            const Vec3 dv = flow.grad_u * (pairs.r.col(c) - start.pair_r_start.col(c)) +
                            (particles.velocity_na.col(j) - start.velocity_pred.col(j)) -
                            (particles.velocity_na.col(i) - start.velocity_pred.col(i));
            carried = 0.5 * dt * slip_velocity(n, dv, particles.omega_na.col(i) - start.omega_pred.col(i),
                                      particles.omega_na.col(j) - start.omega_pred.col(j), ai, aj);
            opening = 0.5 * dt * n.dot(dv);
            was_sliding = start.sliding_start[p] != 0;
        }
        xi -= xi.dot(n) * n;
        const double fn = std::max(0.0, law.kn * abar * (-abar * pairs.gap[p] - opening));   // an opening contact holds nothing
        if (critical && fn <= critical_force) return false;   // frictionless: nothing to decide

        const double kt_e = law.kt * abar;
        const double ft = kt_e * xi.norm();
        const double limit =
            law.tangential_limit(was_sliding ? law.mu_dynamic : law.mu_static, fn, critical_force, bound);
        const bool assumed = trial.sliding[p] != 0;
        // A sliding contact whose trial spring passed through the cone to the far side sticks
        // first: with its force at the edge the solve could not see where the slip stops, and
        // the next solve, with the spring's stiffness, decides whether it holds.
        const bool through = assumed && xi.dot(trial.direction.col(c)) < 0;
        const bool sliding = ft > limit && !through;
        const Vec3 spring_before = trial.spring.col(c), direction_before = trial.direction.col(c);
        const double stiffness_before = trial.stiffness[p];
        bool changed = false;
        if (sliding) {
            // The force at the edge along the trial, linearised about the velocities found:
            // it keeps its size and turns with the slip across t at stiffness edge / |xi|.
            const double edge = law.tangential_limit(law.mu_dynamic, fn, critical_force, bound);
            const double ratio = edge / ft;
            const Vec3 t = xi / xi.norm();
            changed = !assumed || (t - trial.direction.col(c)).norm() > turn_tolerance;
            trial.spring.col(c) = ratio * (xi - (carried - t.dot(carried) * t));
            trial.direction.col(c) = t;
            trial.stiffness[p] = kt_e * ratio;
        } else if (assumed) {
            // Sticks about the linearisation's base: the spring whose force the solve, at the
            // velocities just found, carries to the trial's.
            changed = true;
            trial.spring.col(c) = corrector ? Vec3(xi - carried) : Vec3(pairs.xi.col(c));
            trial.direction.col(c).setZero();
            trial.stiffness[p] = 0;
        }
        trial.touched[p] = sliding != assumed || trial.spring.col(c) != spring_before ||
                           (sliding && (first || trial.direction.col(c) != direction_before ||
                                        trial.stiffness[p] != stiffness_before));
        trial.sliding[p] = sliding;
        return changed;
    });
}

}  // namespace systems
