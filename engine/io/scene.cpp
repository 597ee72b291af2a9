#include "engine/io/scene.hpp"

#include "engine/model/units.hpp"

#include <algorithm>
#include <cmath>

namespace io {

std::vector<Stage> run_stages(const Scene& scene)
{
    if (!scene.stages.empty()) return scene.stages;
    Stage one;
    one.control = scene.control;
    one.value = scene.control == model::Control::stress ? scene.stress : scene.rate;
    one.strain = scene.strain;
    one.transient = scene.output.transient;
    return {one};
}

bool kn_feedback(const Scene& scene)
{
    return !scene.physics.kn && scene.physics.auto_stiffness == model::AutoStiffness::feedback;
}

bool kt_feedback(const Scene& scene)
{
    return kn_feedback(scene) && !scene.physics.kt;
}

double resolved_kn(const Scene& scene)
{
    return scene.physics.kn ? *scene.physics.kn : model::auto_kn(model::unit_rate(scene.rate));
}

double resolved_kt(const Scene& scene)
{
    return scene.physics.kt ? *scene.physics.kt : 0.5 * resolved_kn(scene);
}

double resolved_spring_dt_bound(const Scene& scene)
{
    const auto& n = scene.numerics;
    return n.spring_dt_bound ? *n.spring_dt_bound : model::auto_spring_dt_bound(n.contact_integrator, n.stick_slip_iterations);
}

model::LubricationChoice lubrication_choice(const PhysicsSpec& physics)
{
    // A mobility that jumps at h_max gives the thermal drift a delta function there, which no
    // fixed step resolves (physics.md 4.2, 16): Brownian scenes take the continuous cutoff by default.
    const auto automatic = physics.brownian ? model::LubricationCutoff::continuous : model::LubricationCutoff::sharp;
    return {physics.lubrication, physics.lub_regularisation, physics.lub_max_gap, physics.contact_relaxation_time,
            physics.lub_cutoff.value_or(automatic)};
}

model::LubricationLaw make_lubrication_law(const PhysicsSpec& physics, double kn)
{
    return model::lubrication_law(lubrication_choice(physics), kn);
}

model::StiffnessFeedback stiffness_feedback(const Scene& scene)
{
    model::StiffnessFeedback f;
    f.kn_on = scene.physics.contacts && kn_feedback(scene);
    f.kt_on = f.kn_on && kt_feedback(scene) && scene.physics.mu_static > 0;
    f.overlap_target = scene.physics.overlap_target;
    f.stretch_target = scene.physics.stretch_target;
    f.window = scene.physics.stiffness_window;
    return f;
}

components::ContactStiffness initial_stiffness(const Scene& scene)
{
    components::ContactStiffness s;
    s.kn = resolved_kn(scene);
    s.kt = resolved_kt(scene);
    return s;
}

}  // namespace io
