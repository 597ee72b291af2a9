// skin_test.cpp: the Verlet skin is a cost knob only (docs/performance.md, the skin in every
// solver regime). The list always holds every pair within r_c, and pairs between r_c and
// r_c + skin carry exact zeros, so runs that differ only in the skin follow the same
// trajectory; only the number of rebuilds changes. Checked in both flows from a packing
// dense enough for contacts, at skins from 0.1 to 0.8 against 0.4 (measured: bitwise equal,
// 17, 9, 5 and 3 rebuilds in 300 steps).
#include "engine/model/cell_geometry.hpp"
#include "engine/packing/packing.hpp"
#include "tests/support/reference_world.hpp"
#include "tests/support/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace {

using model::FlowType;

struct SkinRun {
    Eigen::Matrix3Xd position;
    std::uint64_t rebuilds = 0;
    int most_contacts = 0;
    components::Cell cell;
};

SkinRun run_with_skin(FlowType flow, double skin, const io::Configuration& config)
{
    auto scene = test_support::reference_scene(flow, 0.05);
    scene.numerics.skin = skin;
    scene.numerics.fixed_dt = 1e-3;
    scene.numerics.solver = model::Solver::block_jacobi;   // no factor whose pattern follows the list
    auto sim = test_support::make_simulation(scene, config);
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;
    SkinRun out;
    for (int k = 0; k < 300; ++k) {
        sim->program->step(w);
        int contacts = 0;
        for (auto c : w.pairs.contact) contacts += c;
        out.most_contacts = std::max(out.most_contacts, contacts);
    }
    out.position = w.particles.position;
    out.cell = w.cell;
    out.rebuilds = w.neighbours.rebuilds;
    return out;
}

}  // namespace

TEST(Skin, ChangesTheRebuildsButNotTheTrajectory)
{
    const std::vector<double> skins = {0.1, 0.2, 0.4, 0.8};
    for (const FlowType flow : {FlowType::shear, FlowType::extension}) {
        SCOPED_TRACE(test_support::flow_name(flow));
        // One packing for every skin, generated for the widest list (skin 0.8).
        auto widest = test_support::reference_scene(flow, 0.05);
        widest.numerics.skin = skins.back();
        io::GeneratorSpec g;
        g.n = 80;
        g.phi = 0.52;
        g.aspect = {1, 1, 1};
        g.seed = 5;
        const auto config = packing::generate_packing(g, simulation::scene_interaction_range(widest, 1.0));

        const SkinRun base = run_with_skin(flow, 0.4, config);
        EXPECT_GT(base.most_contacts, 0) << "no contact formed: the test would not exercise the contact history";
        std::uint64_t previous_rebuilds = ~0ull;
        for (const double skin : skins) {
            const SkinRun r = skin == 0.4 ? base : run_with_skin(flow, skin, config);
            // Positions are wrapped at rebuilds, so compare minimum images.
            double diff = 0;
            for (Eigen::Index k = 0; k < r.position.cols(); ++k)
                diff = std::max(diff, model::minimum_image(base.cell, r.position.col(k) - base.position.col(k)).r.norm());
            EXPECT_LE(diff, 1e-10) << "skin " << skin;
            EXPECT_LT(r.rebuilds, previous_rebuilds) << "skin " << skin << ": a wider skin must rebuild less often";
            previous_rebuilds = r.rebuilds;
            RecordProperty(std::string(test_support::flow_name(flow)) + "_skin" + std::to_string(skin),
                           "rebuilds " + std::to_string(r.rebuilds) + " max position difference " +
                               test_support::sci(diff));
        }
    }
}
