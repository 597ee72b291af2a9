// The assembled system of five lubricated spheres of two sizes (radii 1 and 1.4) against
// tests/reference/cluster_known_answers_bidisperse.json, a dense system written by an
// independent implementation from physics.md alone: the resistance matrix entry by entry, the
// right-hand sides by origin, their solutions and the stress split.  The code's own pair blocks
// appear on neither side.
#include "engine/model/units.hpp"
#include "systems/solve.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

namespace {

using test_support::tensor;

Eigen::VectorXd vector_of(const nlohmann::json& j)
{
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (std::size_t k = 0; k < j.size(); ++k) v[static_cast<Eigen::Index>(k)] = j[k].get<double>();
    return v;
}

double worst(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

TEST(ClusterKnownAnswer, BidisperseResistanceMatrixRightHandSidesSolutionsAndStressEqualTheIndependentDenseSystem)
{
    const auto ref = test_support::load_json("cluster_known_answers_bidisperse.json");
    ASSERT_EQ(ref.at("flow").get<std::string>(), "shear");
    io::Configuration config;
    config.lx = ref.at("box")[0];
    config.ly = ref.at("box")[1];
    config.lz = ref.at("box")[2];
    const std::size_t n = ref.at("radii").size();
    config.position.resize(3, static_cast<Eigen::Index>(n));
    config.radius = vector_of(ref.at("radii"));
    for (std::size_t k = 0; k < n; ++k) config.position.col(static_cast<Eigen::Index>(k)) = vector_of(ref.at("positions")[k]);

    auto scene = test_support::reference_scene(model::FlowType::shear, ref.at("model").at("rate").get<double>());
    scene.numerics.solver = model::Solver::direct;
    scene.numerics.elide = false;
    auto sim = test_support::make_simulation(scene, config);
    sim->program->evaluate(sim->world);
    const auto& lin = sim->world.linear;
    ASSERT_EQ(lin.dofs_per_particle, 6);

    // The matrix, unknowns 6i + (U, Omega) as the file orders them.
    const auto& rows = ref.at("resistance_matrix");
    Eigen::MatrixXd r(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.size()));
    for (std::size_t a = 0; a < rows.size(); ++a) r.row(static_cast<Eigen::Index>(a)) = vector_of(rows[a]).transpose();
    const Eigen::MatrixXd stored = systems::dense_matrix(lin);
    ASSERT_EQ(stored.rows(), r.rows());
    EXPECT_LE(worst(stored, r), 1e-12 * r.cwiseAbs().maxCoeff());

    // Right-hand sides and solutions by origin (columns: strain, contact, repulsion); no contacts.
    const Eigen::VectorXd b_strain = vector_of(ref.at("rhs_strain")), b_rep = vector_of(ref.at("rhs_repulsion"));
    EXPECT_LE(worst(lin.rhs.col(0), b_strain), 1e-12 * b_strain.cwiseAbs().maxCoeff());
    EXPECT_LE(worst(lin.rhs.col(2), b_rep), 1e-12 * b_rep.cwiseAbs().maxCoeff());
    EXPECT_EQ(lin.rhs.col(1).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::VectorXd x_strain = vector_of(ref.at("solution_strain_driven"));
    const Eigen::VectorXd x_rep = vector_of(ref.at("solution_repulsion_driven"));
    EXPECT_LE(worst(lin.solution.col(0), x_strain), 1e-12 * x_strain.cwiseAbs().maxCoeff());
    EXPECT_LE(worst(lin.solution.col(2), x_rep), 1e-12 * x_rep.cwiseAbs().maxCoeff());

    // The stress by origin, in eta0 eps_dot, against the file's tolerance (1e-10 of the parts).
    const auto& st = sim->world.stress;
    const auto& s = ref.at("stress_over_eta0_epsdot");
    const double tol = 1e-10 * tensor(s.at("total")).cwiseAbs().maxCoeff();
    EXPECT_LE(worst(model::stress_in_eta0_epsdot(st.total()), tensor(s.at("total"))), tol);
    EXPECT_LE(worst(model::stress_in_eta0_epsdot(st.hydrodynamic), tensor(s.at("hydrodynamic"))), tol);
    EXPECT_LE(worst(model::stress_in_eta0_epsdot(st.repulsive), tensor(s.at("repulsive"))), tol);
    const auto resp = model::response_functions(model::stress_in_eta0_epsdot(st.total()), sim->world.flow);
    EXPECT_NEAR(resp.kappa, ref.at("response_total").at("kappa").get<double>(), tol);
}

}  // namespace
