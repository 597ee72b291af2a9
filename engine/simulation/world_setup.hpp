// world_setup.hpp: a World at t = 0 from a scene and a configuration: particles, the cell of
// the scene's flow (a configuration describes the undeformed orthogonal cell; for extension it
// is mapped onto the tilted Kraynik-Reinelt lattice by fractional coordinates), the flow.
#pragma once

#include "engine/io/configuration.hpp"
#include "engine/io/scene.hpp"
#include "components/world.hpp"

#include <optional>
#include <string>

namespace simulation {

void setup_world(components::World& world, const io::Scene& scene, const io::Configuration& config);

// The configuration of a scene: read from particles.config or generated.
io::Configuration scene_configuration(const io::Scene& scene);

// Validates what scene_configuration would use without generating: reads the configuration
// file, or checks the generator's parameters and box (apps' --check).
void check_scene_configuration(const io::Scene& scene);

// A generated box too thin for its N (below twice the interaction range) takes the thinnest
// aspect with the same long edges that fits; returns the one-line note saying so, which the apps
// print (the run folder's scene.toml records the aspect).  Where no aspect helps nothing changes
// and check_scene_configuration refuses the scene, naming the N that would do.
std::optional<std::string> thicken_thin_generator_box(io::Scene& scene);

// The largest interaction range of a scene's particles plus the Verlet skin (a).
double scene_interaction_range(const io::Scene& scene, double largest_radius);

// The smallest in-plane height of a mixed cell (starting rectangle lx x ly, thickness lz) over
// one period of its lattice, Lz included: what must hold twice the interaction range.
double thinnest_height_over_period(double lx, double ly, double lz, double beta3);

}  // namespace simulation
