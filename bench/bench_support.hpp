// bench_support.hpp: the contact-free random packings the benchmarks start from (phi = 0.54,
// generator seed 11; 5:5:2 box below N = 1000, 5:5:1 above), built once per size, and the warm-up
// before the timed steps.
#pragma once

#include "engine/packing/packing.hpp"
#include "engine/simulation/simulation.hpp"

#include <map>

namespace bench_support {

inline const io::Configuration& packing(int n)
{
    static std::map<int, io::Configuration> cache;
    auto it = cache.find(n);
    if (it != cache.end()) return it->second;
    io::GeneratorSpec g;
    g.n = n;
    g.phi = 0.54;
    g.aspect = n < 1000 ? std::array<double, 3>{5, 5, 2} : std::array<double, 3>{5, 5, 1};
    g.seed = 11;
    return cache.emplace(n, packing::generate_packing(g, 2.9)).first->second;
}

// The forces of the start, no output stop, and three steps (the first analysis, allocations) before
// the timed ones.
inline void warm_up(simulation::Simulation& sim)
{
    sim.program().initialise(sim.world());
    sim.world().integrator.next_stop = 1e300;
    for (int k = 0; k < 3; ++k) sim.program().step(sim.world());
}

}  // namespace bench_support
