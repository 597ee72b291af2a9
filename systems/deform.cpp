#include "systems/deform.hpp"

#include "engine/model/cell_geometry.hpp"

namespace systems {

void Deform::operator()(components::World& world) const
{
    const double dt = world.integrator.dt_pending;
    model::advance_cell(world.cell, world.flow, dt);
    world.clock.dt = dt;
    world.clock.time = world.integrator.landed_on_stop ? world.integrator.next_stop : world.clock.time + dt;
    world.clock.step += 1;
}

}  // namespace systems
