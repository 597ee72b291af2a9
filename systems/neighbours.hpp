// neighbours.hpp: Verlet pair list with a skin in the deforming periodic cell (physics.md 3, 4.2):
// a cell list binned in the reduced lattice basis, the minimum image for every candidate.
// Reads position, radius, cell; writes pair_list, pair_geometry, pair_state (history carried by (i, j)).
#pragma once

#include "engine/runtime/access.hpp"
#include "components/world.hpp"
#include "engine/model/pair_range.hpp"   // model::tracking_range(ai, aj, h_max), r_c of physics.md 4.2

#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

namespace systems {

// What the last rebuild by this instance saw; needs_rebuild() needs the cell of the build
// to separate the affine deformation since then from the particles' own motion.
struct NeighbourBuildRecord {
    const components::World* world = nullptr;  // identity only: the world this list was built for
    std::uint64_t rebuilds = 0;            // world.neighbours.rebuilds right after the build
    components::Cell cell;                 // the cell at the build
};

// Buffers of the rebuild, kept between rebuilds only for their capacity (no state: a rebuild
// overwrites all it reads).  Large fresh allocations cost page faults at every rebuild.
struct NeighbourScratch {
    struct Candidate {
        std::int32_t j;
        Eigen::Vector3d r;
    };
    std::vector<std::uint32_t> bin_of, bin_start, member, source_chunk, source_begin;
    std::vector<Eigen::Vector3d> member_frac, member_pos;
    std::vector<double> member_radius;
    std::vector<std::vector<Candidate>> found;
    std::vector<std::size_t> first;   // first pair of each particle, N + 1
    std::vector<std::uint64_t> old_key;
    std::vector<std::uint8_t> old_contact, old_sliding;
    std::vector<Eigen::Vector3d> old_xi;
    std::vector<std::int32_t> count_as_j, cursor;
};

// The list holds every pair (i < j) whose minimum-image separation is below r_c + skin,
// sorted by (i, j), with the geometry of the build configuration.  operator() rebuilds only
// when a pair outside the list could have come within r_c (see needs_rebuild).  One instance
// serves one World; a fresh instance (or another instance's rebuild) forces a rebuild.
struct Neighbours {
    static constexpr std::string_view name = "neighbours";
    static runtime::Access access();

    double skin = 0.2;         // Verlet skin (a); the scene's numerics.skin
    double lub_max_gap = 0.5;  // h_max of the tracking range
    NeighbourBuildRecord last_build{};  // written by rebuild(), read by needs_rebuild()
    NeighbourScratch scratch{};

    // Rebuild when needed; sets world.neighbours.rebuilt_this_step either way.
    void operator()(components::World& world);

    // Unconditional rebuild.  Throws model::Error when a position is not finite or when
    // r_c + skin of the largest pair reaches half the shortest lattice vector (a pair could
    // then be in range through two images).
    void rebuild(components::World& world);

    // Takes the list in `world` (loaded from a checkpoint) as built by this system, so the
    // rebuild test goes on from the bookkeeping saved with it.
    void adopt(components::World& world);

    // True when the list was never built for this world, sizes or radii changed, or the
    // largest non-affine displacement since the build (plus the affine stretch of the skin)
    // could have brought an unlisted pair within r_c.  Without deformation since the build
    // this is "some particle moved more than skin / 2".
    bool needs_rebuild(const components::World& world) const;
};

}  // namespace systems
