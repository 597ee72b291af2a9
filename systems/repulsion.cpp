#include "systems/repulsion.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace systems {

void Repulsion::operator()(components::World& world) const
{
    const auto& pairs = world.pairs;
    const auto& radius = world.particles.radius;
    auto& out = world.interactions;
    const std::size_t n = pairs.size();
    model::RepulsionLaw at = law;
    at.scale = 1.0 / world.control.rate;   // F_R(0) / F_H in the units of the state's rate
    if (out.repulsion.size() != n) out.resize_repulsion(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const tbb::blocked_range<std::size_t>& range) {
        for (std::size_t p = range.begin(); p != range.end(); ++p) {
            if (!pairs.tracked[p]) {
                out.repulsion[p] = 0;
                continue;
            }
            const double ai = radius[pairs.i[p]], aj = radius[pairs.j[p]];
            out.repulsion[p] = at.force(ai, aj, pairs.distance[p] - ai - aj);
        }
    });
}

}  // namespace systems
