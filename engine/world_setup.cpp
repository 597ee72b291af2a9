#include "engine/world_setup.hpp"

#include "engine/cell_geometry.hpp"
#include "engine/error.hpp"
#include "engine/flow_setup.hpp"
#include "engine/packing.hpp"

namespace engine {

void setup_world(World& world, const Scene& scene, const Configuration& config)
{
    const bool shear = scene.flow == FlowType::shear;
    world.cell = make_cell(shear ? components::CellKind::lees_edwards : components::CellKind::kraynik_reinelt,
                           config.lx, config.ly, config.lz);
    world.flow = shear ? make_shear_flow() : make_extension_flow();
    world.microstructure = components::Microstructure{};
    world.microstructure.bin = scene.output.gr_bin;
    world.microstructure.range = scene.output.gr_range;
    const std::size_t n = config.size();
    world.particles.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const auto c = static_cast<Eigen::Index>(k);
        world.particles.position.col(c) =
            shear ? Eigen::Vector3d(config.position.col(c)) : from_reference_frame(world.cell, config.position.col(c));
        world.particles.radius[c] = config.radius[c];
        world.particles.species[k] = config.radius[c] > 1.0 + 1e-9 ? 1 : 0;
    }
    world.pairs = {};
    world.particle_pairs = {};
    world.interactions = {};
    world.linear = {};
    world.stress = {};
    world.clock = {};
    world.integrator = {};
    world.neighbours = {};
    world.repulsion_scale = 1.0 / scene.rate;
}

double scene_interaction_range(const Scene& scene, double largest_radius)
{
    return (2.0 + scene.physics.lub_max_gap) * largest_radius + scene.numerics.skin;
}

void check_scene_configuration(const Scene& scene)
{
    if (scene.particles.config) {
        read_configuration(*scene.particles.config);
        return;
    }
    if (!scene.particles.generator) throw Error(scene.source + ": no particles (set particles.config or [particles.generator])");
    const auto& g = *scene.particles.generator;
    check_generator(g, scene_interaction_range(scene, g.size_ratio));
}

std::optional<std::string> thicken_thin_generator_box(Scene& scene)
{
    if (!scene.particles.generator) return std::nullopt;
    auto& g = *scene.particles.generator;
    const auto note = thicken_thin_box(g, scene_interaction_range(scene, g.size_ratio));
    return note ? std::optional<std::string>("note: " + *note) : std::nullopt;
}

Configuration scene_configuration(const Scene& scene)
{
    if (scene.particles.config) return read_configuration(*scene.particles.config);
    if (!scene.particles.generator) throw Error(scene.source + ": no particles (set particles.config or [particles.generator])");
    const auto& g = *scene.particles.generator;
    return generate_packing(g, scene_interaction_range(scene, g.size_ratio));
}

}  // namespace engine
