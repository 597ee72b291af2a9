// particle_loads.hpp: the force and torque on each particle by origin, from the pair loads of
// the latest solve (F_H and F_H a; docs/python.md): contact (the springs and the dashpot's
// resistance to the imposed flow, as the solve takes them), repulsive (-f_R n on i, +f_R n on j,
// no torque), thermal (the step's drawn force, while one is), and hydrodynamic: drag,
// lubrication and the dashpots' resistance to the particles' own motion, the force that
// balances the others on an inertialess particle (with implicit springs it also holds the
// springs' change over the step, which the solve takes as resistance).
#pragma once

#include "components/world.hpp"

#include <Eigen/Core>

namespace simulation {

using Loads6 = Eigen::Matrix<double, 6, Eigen::Dynamic>;   // per particle: force (rows 0-2), torque (3-5)

struct ParticleLoads {
    Loads6 contact, repulsive, brownian, hydrodynamic;
};

ParticleLoads particle_loads(const components::World& world);

}  // namespace simulation
