// rest_run_test.cpp: a Brownian suspension at rest (run.rate = 0, physics.md 16) through the
// whole run loop and its outputs.
// - the cell does not move: no Lees-Edwards shift, no Kraynik-Reinelt stretch or remap;
// - free spheres (drag only) carry the ideal osmotic stress -n kT I exactly at every row (their
//   thermal stresslet is zero): the pressure is N / V in kT / a^3;
// - the rows and summary.json record the rate 0 and the units of rest.
#include "engine/model/units.hpp"
#include "tests/support/run_folder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

io::Scene free_spheres_at_rest(model::FlowType flow, const std::string& name)
{
    io::Scene s = test_support::small_run_scene(flow, 0.0, 0.2, name);
    s.particles.generator->phi = 0.1;
    s.physics.brownian = true;
    s.physics.lubrication = model::LubricationModel::none;
    s.physics.repulsion = false;
    s.physics.contacts = false;
    s.numerics.fixed_dt = 1e-3;
    s.output.snapshot_interval = 0;
    s.output.checkpoint_interval = 0;
    s.output.gsd = false;
    return s;
}

void expect_rest(model::FlowType flow, const std::string& name)
{
    const io::Scene scene = free_spheres_at_rest(flow, name);
    auto r = test_support::setup_run(scene);
    auto& w = r->world;
    const Eigen::Matrix3d basis = w.cell.basis;
    std::ostringstream log;
    simulation::run(scene, w, *r->program, log);
    EXPECT_NEAR(w.clock.time, scene.strain, 1e-12);
    EXPECT_EQ(w.cell.basis, basis) << "the cell at rest does not deform";
    EXPECT_EQ(w.cell.shift, 0.0);
    EXPECT_EQ(w.cell.remaps, 0);

    const double ideal = static_cast<double>(w.particles.size()) / w.cell.volume();   // n kT in kT / a^3
    const auto rows = test_support::read_series(scene.output.dir + "/timeseries.tsv");
    ASSERT_EQ(rows.size(), 21u);
    for (std::size_t k = 0; k < rows.size(); ++k) {   // the first and the last without a step: kinetic part only
        const auto& row = rows[k];
        EXPECT_EQ(row.at("rate"), 0.0);
        EXPECT_NEAR(-(row.at("sxx_FR") + row.at("syy_FR") + row.at("szz_FR")) / 3.0, ideal, 1e-9 * ideal) << k;
        EXPECT_NEAR(row.at("sxy_FR"), 0.0, 1e-12) << k;
        // pressure is in kT / (12 pi a^3) at rest
        EXPECT_NEAR(row.at("pressure"), 12.0 * model::pi * ideal, 1e-8 * ideal) << k;
    }
    const std::string series = test_support::read_file(scene.output.dir + "/timeseries.tsv");
    EXPECT_NE(series.find("at rest (Pe = 0)"), std::string::npos);
    const std::string summary = test_support::read_file(scene.output.dir + "/summary.json");
    EXPECT_NE(summary.find("\"rate\": 0,"), std::string::npos) << summary;
    EXPECT_NE(summary.find("Pe = 6 pi eta0 a^3 gamma_dot_ref/kT = 0, at rest"), std::string::npos) << summary;
    EXPECT_NE(summary.find("stress (eps_dot kappa) in kT/a^3"), std::string::npos) << summary;
    std::filesystem::remove_all(scene.output.dir);
}

TEST(RestRun, ShearCellAtRestHoldsStillWithTheIdealOsmoticPressure)
{
    expect_rest(model::FlowType::shear, "rest_shear");
}

TEST(RestRun, ExtensionCellAtRestHoldsStillWithTheIdealOsmoticPressure)
{
    expect_rest(model::FlowType::extension, "rest_extension");
}

}  // namespace
