#include "engine/simulation/world_setup.hpp"

#include "engine/model/cell_geometry.hpp"
#include "engine/model/error.hpp"
#include "engine/model/flow_setup.hpp"
#include "engine/model/pair_range.hpp"
#include "engine/model/units.hpp"
#include "engine/packing/packing.hpp"

#include <Eigen/LU>

#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace simulation {

void setup_world(components::World& world, const io::Scene& scene, const io::Configuration& config)
{
    const bool shear = scene.flow == model::FlowType::shear;
    const auto kind = shear                                ? components::CellKind::lees_edwards
                      : scene.flow == model::FlowType::extension ? components::CellKind::kraynik_reinelt
                                                          : components::CellKind::mixed;
    world.cell = model::make_cell(kind, config.lx, config.ly, config.lz, scene.beta3);
    world.flow = shear                                ? model::make_shear_flow()
                 : scene.flow == model::FlowType::extension ? model::make_extension_flow()
                                                     : model::make_mixed_flow(scene.beta3);
    if (scene.rate == 0) world.flow = model::at_rest(world.flow);
    world.microstructure = components::Microstructure{};
    world.microstructure.bin = scene.output.gr_bin;
    world.microstructure.range = scene.output.gr_range;
    const std::size_t n = config.size();
    world.particles.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const auto c = static_cast<Eigen::Index>(k);
        world.particles.position.col(c) =
            shear ? Eigen::Vector3d(config.position.col(c)) : model::from_reference_frame(world.cell, config.position.col(c));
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
    world.control = {};
    world.control.rate = model::unit_rate(scene.rate);
    world.control.stress_target = scene.control == model::Control::stress ? scene.stress : 0.0;
}

double scene_interaction_range(const io::Scene& scene, double largest_radius)
{
    // The widest pair is two of the largest spheres (tracking_range grows with both radii).
    return model::tracking_range(largest_radius, largest_radius, scene.physics.lub_max_gap) + scene.numerics.skin;
}

double thinnest_height_over_period(double lx, double ly, double lz, double beta3)
{
    auto cell = model::make_cell(components::CellKind::mixed, lx, ly, lz, beta3);
    const auto flow = model::make_mixed_flow(beta3);
    const int samples = 400;
    const double step = model::period_strain(cell) / flow.eps_dot / samples;
    double least = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= samples; ++k) {
        // The reduced basis's in-plane heights: the cell's thickness across each lattice row.
        const Eigen::Vector3d u = cell.reduced.col(0), v = cell.reduced.col(1), w = cell.reduced.col(2);
        const double volume = std::abs(cell.reduced.determinant());
        least = std::min({least, volume / v.cross(w).norm(), volume / w.cross(u).norm(), lz});
        if (k < samples) model::advance_cell(cell, flow, step);
    }
    return least;
}

namespace {

// A mixed cell deforms through thinner shapes than the box it starts from; its thinnest
// moment must still hold twice the interaction range, or the run would stop there.
void check_mixed_cell(const io::Scene& scene, double lx, double ly, double lz, double largest_radius)
{
    if (scene.flow != model::FlowType::mixed) return;
    const double aspect = model::mixed_aspect(scene.beta3);
    if (std::abs(lx / ly - aspect) > 1e-9 * aspect) {
        std::ostringstream o;
        o << scene.source << ": a mixed flow at beta3 = " << scene.beta3 << " starts from a flow plane with Lx/Ly = "
          << aspect << " (physics.md 3.4); the configuration's is " << lx << " x " << ly << " a (make it with "
          << "suspflow-init --beta3 " << scene.beta3 << ")";
        throw model::Error(o.str());
    }
    const double thinnest = thinnest_height_over_period(lx, ly, lz, scene.beta3);
    const double range = scene_interaction_range(scene, largest_radius);
    if (thinnest < 2.0 * range) {
        std::ostringstream o;
        o << scene.source << ": the mixed cell at beta3 = " << scene.beta3 << " (box " << lx << " x " << ly << " x " << lz
          << " a) is " << thinnest << " a thin at its thinnest moment of the period, below twice the interaction range "
          << 2.0 * range << " a; use more particles or a smaller beta3";
        throw model::Error(o.str());
    }
}

}  // namespace

void check_scene_configuration(const io::Scene& scene)
{
    if (scene.particles.config) {
        const auto config = io::read_configuration(*scene.particles.config);
        check_mixed_cell(scene, config.lx, config.ly, config.lz, config.radius.maxCoeff());
        return;
    }
    if (!scene.particles.generator) throw model::Error(scene.source + ": no particles (set particles.config or [particles.generator])");
    const auto& g = *scene.particles.generator;
    const auto box = packing::packing_box(g);
    check_mixed_cell(scene, box[0], box[1], box[2], g.size_ratio);   // first: it names the cause for a mixed cell
    packing::check_generator(g, scene_interaction_range(scene, g.size_ratio));
}

std::optional<std::string> thicken_thin_generator_box(io::Scene& scene)
{
    if (!scene.particles.generator) return std::nullopt;
    auto& g = *scene.particles.generator;
    std::string notes;
    // The mixed cell starts from a rectangle of one shape (physics.md 3.4): the aspect keeps its
    // flow-plane area and thickness and takes that shape (again after a thickening, which may
    // have raised an in-plane edge; a cell still too thin is refused by the period check).
    auto shape_for_mixed_flow = [&](bool say) {
        if (scene.flow != model::FlowType::mixed) return;
        const double area = g.aspect[0] * g.aspect[1], ratio = model::mixed_aspect(scene.beta3);
        if (std::abs(g.aspect[0] / g.aspect[1] - ratio) <= 1e-9 * ratio) return;
        g.aspect = {std::sqrt(area * ratio), std::sqrt(area / ratio), g.aspect[2]};
        if (!say) return;
        std::ostringstream o;
        o << "note: the mixed flow at beta3 = " << scene.beta3 << " starts from a flow plane of Lx/Ly = " << ratio
          << "; using aspect " << g.aspect[0] << ":" << g.aspect[1] << ":" << g.aspect[2];
        notes = o.str();
    };
    shape_for_mixed_flow(true);
    if (const auto note = packing::thicken_thin_box(g, scene_interaction_range(scene, g.size_ratio))) {
        notes += (notes.empty() ? "note: " : "; ") + *note;
        shape_for_mixed_flow(false);
        if (scene.flow == model::FlowType::mixed) {
            std::ostringstream o;
            o << ", shaped for the mixed flow as " << g.aspect[0] << ":" << g.aspect[1] << ":" << g.aspect[2];
            notes += o.str();
        }
    }
    return notes.empty() ? std::nullopt : std::optional<std::string>(notes);
}

io::Configuration scene_configuration(const io::Scene& scene)
{
    if (scene.particles.config) return io::read_configuration(*scene.particles.config);
    if (!scene.particles.generator) throw model::Error(scene.source + ": no particles (set particles.config or [particles.generator])");
    const auto& g = *scene.particles.generator;
    return packing::generate_packing(g, scene_interaction_range(scene, g.size_ratio));
}

}  // namespace simulation
