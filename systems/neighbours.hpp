// neighbours.hpp: Verlet pair list with a skin in the deforming periodic cell (physics.md 3, 4.2):
// a cell list binned in the reduced lattice basis, the minimum image for every candidate.
// Reads position, radius, cell; writes pair_list, pair_geometry, pair_state (history carried by (i, j)).
#pragma once

#include "engine/access.hpp"
#include "engine/world.hpp"
#include "systems/shared/pair_range.hpp"   // tracking_range(ai, aj, h_max), r_c of physics.md 4.2

#include <cstdint>
#include <string_view>

namespace systems {

// What the last rebuild by this instance saw; needs_rebuild() needs the cell of the build
// to separate the affine deformation since then from the particles' own motion.
struct NeighbourBuildRecord {
    const engine::World* world = nullptr;  // identity only: the world this list was built for
    std::uint64_t rebuilds = 0;            // world.neighbours.rebuilds right after the build
    components::Cell cell;                 // the cell at the build
};

// The list holds every pair (i < j) whose minimum-image separation is below r_c + skin,
// sorted by (i, j), with the geometry of the build configuration.  operator() rebuilds only
// when a pair outside the list could have come within r_c (see needs_rebuild).  One instance
// serves one World; a fresh instance (or another instance's rebuild) forces a rebuild.
struct Neighbours {
    static constexpr std::string_view name = "neighbours";
    static engine::Access access();

    double skin = 0.4;         // Verlet skin (a)
    double lub_max_gap = 0.5;  // h_max of the tracking range
    NeighbourBuildRecord last_build{};  // written by rebuild(), read by needs_rebuild()

    // Rebuild when needed; sets world.neighbours.rebuilt_this_step either way.
    void operator()(engine::World& world);

    // Unconditional rebuild.  Throws engine::Error when a position is not finite or when
    // r_c + skin of the largest pair reaches half the shortest lattice vector (a pair could
    // then be in range through two images).
    void rebuild(engine::World& world);

    // True when the list was never built for this world, sizes or radii changed, or the
    // largest non-affine displacement since the build (plus the affine stretch of the skin)
    // could have brought an unlisted pair within r_c.  Without deformation since the build
    // this is "some particle moved more than skin / 2".
    bool needs_rebuild(const engine::World& world) const;
};

}  // namespace systems
