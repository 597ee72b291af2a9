#include "engine/scene.hpp"

#include <algorithm>
#include <cmath>

namespace engine {

double auto_kn(double rate)
{
    const double grow = std::pow(std::max(rate / 0.02, 1.0), 2.5);
    return 1e4 * std::min(grow, 100.0);
}

double stress_start_rate(double stress)
{
    // eps_dot kappa = stress with eps_dot in eps_dot0 = F_R(0)/(12 pi eta0 a^2): rate = 12 pi stress / kappa.
    constexpr double pi = 3.14159265358979323846, kappa = 50.0;
    return 12.0 * pi * stress / kappa;
}

std::vector<Stage> run_stages(const Scene& scene)
{
    if (!scene.stages.empty()) return scene.stages;
    Stage one;
    one.control = scene.control;
    one.value = scene.control == Control::stress ? scene.stress : scene.rate;
    one.strain = scene.strain;
    one.transient = scene.output.transient;
    return {one};
}

bool kn_feedback(const Scene& scene)
{
    return !scene.physics.kn && scene.physics.auto_stiffness == AutoStiffness::feedback;
}

bool kt_feedback(const Scene& scene)
{
    return kn_feedback(scene) && !scene.physics.kt;
}

double resolved_kn(const Scene& scene)
{
    return scene.physics.kn ? *scene.physics.kn : auto_kn(scene.rate);
}

double resolved_kt(const Scene& scene)
{
    return scene.physics.kt ? *scene.physics.kt : 0.5 * resolved_kn(scene);
}

double auto_spring_dt_bound(ContactIntegrator integrator)
{
    return integrator == ContactIntegrator::explicit_springs ? 1.0 : 0.0;
}

double resolved_spring_dt_bound(const Scene& scene)
{
    const auto& n = scene.numerics;
    return n.spring_dt_bound ? *n.spring_dt_bound : auto_spring_dt_bound(n.contact_integrator);
}

}  // namespace engine
