// bench_support.hpp: the contact-free random packings the benchmarks start from (phi = 0.54,
// generator seed 11; 5:5:2 box below N = 1000, 5:5:1 above), built once per size.
#pragma once

#include "engine/packing/packing.hpp"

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

}  // namespace bench_support
