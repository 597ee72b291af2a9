// reference_world.hpp: test helpers to build a World and its program from a configuration
// file of tests/reference and a scene, and to compare tensors with a relative tolerance.
#pragma once

#include "engine/io/configuration.hpp"
#include "engine/io/scene.hpp"
#include "components/world.hpp"
#include "engine/simulation/world_setup.hpp"
#include "engine/simulation/program.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <memory>
#include <string>

namespace test_support {

inline std::string reference_path(const std::string& name)
{
    return std::string(SUSPFLOW_REFERENCE_DIR) + "/" + name;
}

inline nlohmann::json load_json(const std::string& name)
{
    std::ifstream in(reference_path(name));
    return nlohmann::json::parse(in);
}

inline Eigen::Matrix3d tensor(const nlohmann::json& j)
{
    Eigen::Matrix3d m;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) m(a, b) = j.at(static_cast<std::size_t>(a)).at(static_cast<std::size_t>(b)).get<double>();
    return m;
}

// The scene of the reference files: kn = 1e4, kt = 5e3, t_c = 1e-3 (hydrodynamic units), mu = 1,
// explicit springs (the scheme of the independent implementation); solves to 1e-10 (the default
// 1e-6 is looser than the 1e-9 comparisons of the reference tests).
inline io::Scene reference_scene(model::FlowType flow, double rate)
{
    io::Scene s;
    s.flow = flow;
    s.rate = rate;
    s.physics.kn = 1e4;
    s.physics.kt = 5e3;
    s.numerics.solver_tolerance = 1e-10;
    s.numerics.contact_integrator = model::ContactIntegrator::explicit_springs;
    return s;
}

// Two spheres in a 30^3 box, far from every periodic image.
inline io::Configuration two_spheres(const Eigen::Vector3d& xi, double ai, const Eigen::Vector3d& xj, double aj)
{
    io::Configuration c;
    c.lx = c.ly = c.lz = 30;
    c.position.resize(3, 2);
    c.position.col(0) = xi;
    c.position.col(1) = xj;
    c.radius.resize(2);
    c.radius << ai, aj;
    return c;
}

struct Simulation {
    components::World world;
    std::unique_ptr<runtime::StepProgram> program;
};

inline std::unique_ptr<Simulation> make_simulation(const io::Scene& scene, const io::Configuration& config)
{
    auto sim = std::make_unique<Simulation>();
    simulation::setup_world(sim->world, scene, config);
    sim->program = simulation::make_program(scene, sim->world);
    sim->program->initialise(sim->world);
    return sim;
}

}  // namespace test_support
