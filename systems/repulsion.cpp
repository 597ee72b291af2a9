#include "systems/repulsion.hpp"

#include "systems/shared/pair_loop.hpp"

#include <cmath>

namespace systems {

void Repulsion::operator()(components::World& world) const
{
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    auto& out = world.interactions;
    const std::size_t n = pairs.size();
    model::RepulsionLaw at = law;
    at.scale = strength / world.control.rate;   // F_R(0) / F_H in the units of the state's rate
    if (out.repulsion.size() != n) out.resize_repulsion(n);
    for_each_pair(n, [&](std::size_t p) {
        if (!pairs.tracked[p]) {
            out.repulsion[p] = 0;
            return;
        }
        const double ai = radius[pairs.i[p]], aj = radius[pairs.j[p]];
        out.repulsion[p] = at.force(ai, aj, pairs.distance[p] - ai - aj);
    });
}

}  // namespace systems
