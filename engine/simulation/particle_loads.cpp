#include "engine/simulation/particle_loads.hpp"

namespace simulation {

ParticleLoads particle_loads(const components::World& world)
{
    const auto n = static_cast<Eigen::Index>(world.particles.size());
    const auto& pairs = world.pairs;
    const auto& inter = world.interactions;
    ParticleLoads out;
    for (Loads6* m : {&out.contact, &out.repulsive, &out.brownian, &out.hydrodynamic}) m->setZero(6, n);
    const bool contact = static_cast<std::size_t>(inter.load_contact.cols()) == pairs.size();
    const bool repulsion = inter.repulsion.size() == pairs.size();
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        const auto col = static_cast<Eigen::Index>(p);
        const Eigen::Index i = pairs.i[p], j = pairs.j[p];
        if (contact) {
            out.contact.col(i) += inter.load_contact.col(col).head<6>();
            out.contact.col(j) += inter.load_contact.col(col).tail<6>();
        }
        if (repulsion) {
            const Eigen::Vector3d f = inter.repulsion[p] * pairs.normal.col(col);
            out.repulsive.col(i).head<3>() -= f;
            out.repulsive.col(j).head<3>() += f;
        }
    }
    if (world.brownian.drawn && world.brownian.force.cols() == n) out.brownian = world.brownian.force;
    out.hydrodynamic = -(out.contact + out.repulsive + out.brownian);
    return out;
}

}  // namespace simulation
