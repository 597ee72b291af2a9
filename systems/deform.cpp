#include "systems/deform.hpp"

#include "engine/cell_geometry.hpp"

namespace systems {

void Deform::operator()(engine::World& world) const
{
    const double dt = world.integrator.dt_pending;
    engine::advance_cell(world.cell, world.flow, dt);
    world.clock.dt = dt;
    world.clock.time = world.integrator.landed_on_stop ? world.integrator.next_stop : world.clock.time + dt;
    world.clock.step += 1;
}

}  // namespace systems
