#include "engine/simulation/state_checks.hpp"

#include "engine/model/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace simulation {

namespace {

[[noreturn]] void fail(const components::World& world, const std::string& what)
{
    std::ostringstream m;
    m.precision(6);
    m << "numerical failure at step " << world.clock.step << ", strain " << world.clock.time << ": " << what;
    throw model::NumericalFailure(m.str());
}

std::string pair_name(const components::World& world, std::size_t k)
{
    return "pair " + std::to_string(k) + " (particles " + std::to_string(world.pairs.i[k]) + " and " +
           std::to_string(world.pairs.j[k]) + ")";
}

template <class Matrix>
void check_columns(const components::World& world, const Matrix& m, const char* quantity, bool per_pair)
{
    if (m.allFinite()) return;
    for (Eigen::Index c = 0; c < m.cols(); ++c)
        if (!m.col(c).allFinite())
            fail(world, std::string("non-finite ") + quantity + " of " +
                            (per_pair ? pair_name(world, static_cast<std::size_t>(c))
                                      : "particle " + std::to_string(c)));
}

}  // namespace

void check_state(const components::World& world, const io::Scene& scene)
{
    const auto& p = world.particles;
    check_columns(world, p.position, "position", false);
    check_columns(world, p.velocity_na, "velocity", false);
    check_columns(world, p.omega_na, "angular velocity", false);
    const auto& f = world.interactions;
    if (static_cast<std::size_t>(f.load_contact.cols()) == world.pairs.size())
        check_columns(world, f.load_contact, "contact force", true);
    if (static_cast<std::size_t>(f.load_strain.cols()) == world.pairs.size())
        check_columns(world, f.load_strain, "lubrication force", true);
    for (std::size_t k = 0; k < f.repulsion.size(); ++k)
        if (!std::isfinite(f.repulsion[k])) fail(world, "non-finite repulsive force of " + pair_name(world, k));

    const auto& q = world.pairs;
    const double limit = scene.numerics.max_overlap;
    for (std::size_t k = 0; k < q.size(); ++k) {
        if (!q.contact[k]) continue;
        const double ai = p.radius[q.i[k]], aj = p.radius[q.j[k]];
        const double fraction = (ai + aj - q.distance[k]) / std::min(ai, aj);
        if (!(fraction <= limit)) {
            std::ostringstream m;
            m.precision(6);
            m << "overlap " << fraction << " of the smaller radius in " << pair_name(world, k)
              << " exceeds numerics.max_overlap = " << limit;
            // Above frictional jamming the contact network can only flow by overlapping, so a
            // stiffer kn postpones the stop but does not prevent it.
            double solid = 0;
            for (Eigen::Index c = 0; c < p.radius.size(); ++c) solid += p.radius[c] * p.radius[c] * p.radius[c];
            const double phi = 4.0 / 3.0 * 3.14159265358979 * solid / world.cell.volume();
            if (scene.physics.mu_static > 0 && phi > 0.58)
                m << " (phi = " << phi << " is above frictional jamming, about 0.58 at mu >= 0.5: the network flows only by"
                  << " overlapping; lower phi or physics.mu)";
            else
                m << " (contacts too soft for this rate: raise physics.kn or lower numerics.disp_max)";
            fail(world, m.str());
        }
    }
}

}  // namespace simulation
