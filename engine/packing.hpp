// packing.hpp: random overlap-free packings of mono- and bidisperse spheres (physics.md 12).
#pragma once

#include "engine/configuration.hpp"
#include "engine/scene.hpp"

namespace engine {

// Box from N, phi, the size ratio and the aspect (physics.md 12).  Throws engine::Error when
// the thinnest box edge is below twice `interaction_range` (suggesting a thicker aspect).
// Deterministic for a given seed; max overlap below 1e-3 a for phi up to 0.60 or more.
Configuration generate_packing(const GeneratorSpec& spec, double interaction_range);

}  // namespace engine
