#include "systems/integrate.hpp"

#include "engine/model/cell_geometry.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

namespace systems {

namespace {

void wrap_all(components::World& world)
{
    auto& x = world.particles.position;
    tbb::parallel_for(Eigen::Index{0}, x.cols(), [&](Eigen::Index k) { x.col(k) = model::wrap(world.cell, x.col(k)); });
}

// X + U^- dt from the state kept at the step start (predictor and Euler moves).
void move_with_start_velocity(components::World& world)
{
    const auto& s = world.integrator;
    const double dt = s.dt_pending;
    const Eigen::Matrix3d& l = world.flow.grad_u;
    auto& x = world.particles.position;
    tbb::parallel_for(Eigen::Index{0}, x.cols(), [&](Eigen::Index k) {
        x.col(k) = s.position_start.col(k) + (l * s.position_start.col(k) + s.velocity_pred.col(k)) * dt;
    });
}

// Remap the Kraynik-Reinelt lattice when its period strain is reached, then wrap.
void finish_step(components::World& world)
{
    if (model::remap_due(world.cell)) model::remap_cell(world.cell);
    wrap_all(world);
}

}  // namespace

double adaptive_dt(const components::World& world, const StepControl& control)
{
    if (control.fixed_dt) return *control.fixed_dt;
    const auto& v = world.particles.velocity_na;
    const double max_u = tbb::parallel_reduce(
        tbb::blocked_range<Eigen::Index>(0, v.cols(), 1024), 0.0,
        [&](const tbb::blocked_range<Eigen::Index>& r, double m) {
            for (Eigen::Index k = r.begin(); k != r.end(); ++k) m = std::max(m, v.col(k).norm());
            return m;
        },
        [](double a, double b) { return std::max(a, b); });
    const double speed = std::max(max_u, world.pairs.max_slip_speed);
    // The second bound caps the strain per step at disp_max / a (gamma_dot_ref = 1).
    double dt = speed > 0 ? std::min(control.disp_max / speed, control.disp_max) : control.disp_max;
    if (control.spring_dt_max > 0) dt = std::min(dt, control.spring_dt_max);
    if (control.dt_max > 0) dt = std::min(dt, control.dt_max);
    if (control.dt_min > 0) dt = std::max(dt, control.dt_min);
    return dt;
}

void StepStart::operator()(components::World& world) const
{
    auto& s = world.integrator;
    const auto& pairs = world.pairs;
    s.position_start = world.particles.position;
    s.velocity_pred = world.particles.velocity_na;
    s.omega_pred = world.particles.omega_na;
    s.pair_r_start = pairs.r;
    s.pair_shift_start = pairs.shift;
    s.pair_normal_start = pairs.normal;
    s.xi_start = pairs.xi;
    s.contact_start = pairs.contact;
    s.sliding_start = pairs.sliding;
    s.tracked_start = pairs.tracked;
    if (choose) choose_step(world, control);
}

void choose_step(components::World& world, const StepControl& control)
{
    auto& s = world.integrator;
    // Clip so as not to pass the next output/end time or the next KR remap.
    double dt = adaptive_dt(world, control);
    s.landed_on_stop = false;
    const double to_stop = s.next_stop - world.clock.time;
    if (dt >= to_stop * (1 - 1e-12)) {
        dt = to_stop;
        s.landed_on_stop = true;
    }
    const double to_remap = model::strain_to_remap(world.cell, world.flow);
    if (dt > to_remap) {
        dt = to_remap;
        s.landed_on_stop = false;
    }
    s.dt_pending = dt;
}

void PredictorMove::operator()(components::World& world) const { move_with_start_velocity(world); }

void CorrectorMove::operator()(components::World& world) const
{
    const auto& s = world.integrator;
    const double dt = s.dt_pending;
    const Eigen::Matrix3d& l = world.flow.grad_u;
    auto& x = world.particles.position;
    const auto& v_plus = world.particles.velocity_na;
    tbb::parallel_for(Eigen::Index{0}, x.cols(), [&](Eigen::Index k) {
        const Eigen::Vector3d u_minus = l * s.position_start.col(k) + s.velocity_pred.col(k);
        const Eigen::Vector3d u_plus = l * x.col(k) + v_plus.col(k);
        x.col(k) = s.position_start.col(k) + 0.5 * (u_minus + u_plus) * dt;
    });
    finish_step(world);
}

void EulerMove::operator()(components::World& world) const
{
    move_with_start_velocity(world);
    finish_step(world);
}

}  // namespace systems
