// column_stresslet.hpp: the stresslet that the velocities of one column of the latest solution
// drive through the pair resistances of the current state, summed over pairs (F_H a): the
// lubrication stresslet of a lubricated pair, sym(r F) of the dashpot's force for a contact
// (physics.md 9).  The thermal stress takes it for the thermal force's column (physics.md 16).
#pragma once

#include "components/world.hpp"

#include <Eigen/Core>

namespace systems {

Eigen::Matrix3d column_stresslet(const components::World& world, int column);

}  // namespace systems
