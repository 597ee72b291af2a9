// doublet.hpp: two equal spheres in contact in an imposed flow, and the tangential force of the
// rigid doublet of force and torque balance (drag only), for the known answers of the contact springs.
#pragma once

#include "systems/contacts.hpp"
#include "tests/support/reference_world.hpp"

#include <cmath>
#include <functional>
#include <memory>

namespace test_support {

// Two equal spheres (a = 1) touching in the flow plane along n, drag only (squeeze-only
// lubrication: the contact dashpot is normal and the rigid doublet does not approach), no
// repulsion, mu = 1; kt from the target kt M_t dt, kn = 2 kt.
struct Doublet {
    io::Scene scene;
    std::unique_ptr<test_support::Simulation> sim;
    double kt = 0;

    // `adjust` changes the scene before the simulation is made (friction, the stick-slip iteration).
    Doublet(model::FlowType flow, double theta, double z, double dt, model::ContactIntegrator integrator,
            const std::function<void(io::Scene&)>& adjust = {})
    {
        scene = test_support::reference_scene(flow, 0.05);
        scene.physics.repulsion = false;
        scene.physics.lubrication = model::LubricationModel::normal;
        scene.numerics.contact_integrator = integrator;
        scene.numerics.fixed_dt = dt;
        model::ContactLaw law;
        law.kn = law.kt = 1;
        const auto dashpot = io::make_lubrication_law(scene.physics, 1.0);
        const double mt = systems::spring_rate(1, 1, law, dashpot, 1.0).mobility_t;
        kt = z / (mt * dt);
        scene.physics.kt = kt;
        scene.physics.kn = 2 * kt;
        const Eigen::Vector3d n(std::cos(theta), std::sin(theta), 0), c(15, 15, 15);
        if (adjust) adjust(scene);
        sim = test_support::make_simulation(scene, two_spheres(c - 0.99995 * n, 1.0, c + 0.99995 * n, 1.0));
        sim->world.integrator.next_stop = 1e300;
    }

    // Tangential contact force on j of the rigid doublet at the current separation and normal:
    // force balance F^C_j = (d/2)(omega x n - L n), torque balance for omega (spin d omega / 2).
    Eigen::Vector3d rigid_force() const
    {
        const auto& w = sim->world;
        const Eigen::Vector3d n = w.pairs.normal.col(0);
        const double d = w.pairs.distance[0];
        const Eigen::Vector3d ln = w.flow.grad_u * n;
        const Eigen::Vector3d omega = (4.0 / 3.0 * w.flow.omega_inf + 0.5 * d * n.cross(ln)) / (7.0 / 3.0 * 0.5 * d);
        const Eigen::Vector3d f = 0.5 * d * (omega.cross(n) - ln);
        return f - n.dot(f) * n;
    }
    Eigen::Vector3d spring_force() const { return -kt * sim->world.pairs.xi.col(0); }   // on j
};

}  // namespace test_support
