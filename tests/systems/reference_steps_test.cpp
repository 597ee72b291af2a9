// Known answers for 20 fixed predictor-corrector steps with friction, both flows: stresses at the
// output steps, positions, springs and contact counts after 20 steps, for the monodisperse
// conf_N500_contacts.txt (steps_known_answers_friction.json) and the bidisperse
// conf_N400_bidisperse14.txt (steps_known_answers_friction_bidisperse.json, from
// tests/reference/independent, written from physics.md alone).
#include "engine/model/units.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using test_support::tensor;

int count(const std::vector<std::uint8_t>& flags)
{
    int n = 0;
    for (auto f : flags) n += f;
    return n;
}

void run_case(const nlohmann::json& ref, const nlohmann::json& c, const std::string& conf_name)
{
    const auto& proto = ref.at("protocol");
    const std::string flow = c.at("flow");
    SCOPED_TRACE(flow);
    auto scene = test_support::reference_scene(flow == "shear" ? model::FlowType::shear : model::FlowType::extension,
                                               proto.at("rate_eps_dot_over_eps_dot0").get<double>());
    scene.physics.kn = proto.at("kn").get<double>();
    scene.physics.kt = proto.at("kt").get<double>();
    scene.numerics.fixed_dt = proto.at("dt").get<double>();
    const int steps = proto.at("K").get<int>();
    const auto config = io::read_configuration(test_support::reference_path(conf_name));
    auto sim = test_support::make_simulation(scene, config);
    auto& w = sim->world;
    w.integrator.next_stop = 1e300;

    std::size_t next_output = 0;
    const auto& outputs = c.at("outputs");
    for (int k = 0; k <= steps; ++k) {
        if (next_output < outputs.size() && outputs[next_output].at("step").get<int>() == k) {
            const auto& o = outputs[next_output++];
            SCOPED_TRACE("step " + std::to_string(k));
            sim->program->evaluate(w);
            const Eigen::Matrix3d total = model::stress_in_eta0_epsdot(w.stress.total());
            const double tol = 1e-8 * tensor(o.at("total")).cwiseAbs().maxCoeff();
            EXPECT_LE((total - tensor(o.at("total"))).cwiseAbs().maxCoeff(), tol);
            EXPECT_LE((model::stress_in_eta0_epsdot(w.stress.hydrodynamic) - tensor(o.at("hydro"))).cwiseAbs().maxCoeff(), tol);
            EXPECT_LE((model::stress_in_eta0_epsdot(w.stress.contact) - tensor(o.at("contact"))).cwiseAbs().maxCoeff(), tol);
            EXPECT_LE((model::stress_in_eta0_epsdot(w.stress.repulsive) - tensor(o.at("repulsion"))).cwiseAbs().maxCoeff(), tol);
            const auto r = model::response_functions(total, w.flow);
            const double kappa = o.at("kappa").get<double>();
            EXPECT_NEAR(r.kappa, kappa, 1e-8 * std::abs(kappa));
            EXPECT_NEAR(r.lambda0, o.at("lambda0").get<double>(), 1e-8 * std::abs(kappa));
            EXPECT_NEAR(r.lambda3, o.at("lambda3").get<double>(), 1e-8 * std::abs(kappa));
            EXPECT_NEAR(r.pressure, o.at("p").get<double>(), 1e-8 * std::abs(kappa));
            EXPECT_EQ(count(w.pairs.tracked), o.at("n_tracked").get<int>());
            EXPECT_EQ(count(w.pairs.contact), o.at("n_contacts").get<int>());
            EXPECT_EQ(count(w.pairs.sliding), o.at("n_sliding").get<int>());
        }
        if (k < steps) sim->program->step(w);
    }

    EXPECT_NEAR(w.clock.time, steps * proto.at("dt").get<double>(), 1e-15);
    EXPECT_NEAR(w.cell.shift, c.at("final_Delta").get<double>(), 1e-12);
    EXPECT_NEAR(w.cell.eps_since_remap, c.at("final_eps").get<double>(), 1e-12);
    for (const auto& [key, value] : c.at("positions_after_K").items()) {
        const Eigen::Vector3d x = w.particles.position.col(std::stoi(key));
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(x[a], value.at(static_cast<std::size_t>(a)).get<double>(), 1e-10) << key;
    }
    const Eigen::Vector3d sum = w.particles.position.rowwise().sum();
    for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(sum[a], c.at("positions_after_K_sum").at(static_cast<std::size_t>(a)).get<double>(),
                    static_cast<double>(w.particles.size()) * 1e-10);
    EXPECT_EQ(count(w.pairs.contact), c.at("n_contacts_after_K").get<int>());
    EXPECT_EQ(count(w.pairs.sliding), c.at("n_sliding_after_K").get<int>());
    double xi_abs = 0;
    for (std::size_t p = 0; p < w.pairs.size(); ++p)
        if (w.pairs.contact[p]) xi_abs += w.pairs.xi.col(static_cast<Eigen::Index>(p)).cwiseAbs().sum();
    EXPECT_NEAR(xi_abs, c.at("xi_after_K_sum_abs").get<double>(), 1e-9);
}

void run_file_case(const char* file, int index, const char* conf_name)
{
    const auto ref = test_support::load_json(file);
    run_case(ref, ref.at("cases").at(static_cast<std::size_t>(index)), conf_name);
}

constexpr const char* mono = "steps_known_answers_friction.json";
constexpr const char* bidisperse = "steps_known_answers_friction_bidisperse.json";

TEST(ReferenceSteps, TwentyPredictorCorrectorStepsWithFrictionMatchInShear) { run_file_case(mono, 0, "conf_N500_contacts.txt"); }

TEST(ReferenceSteps, TwentyPredictorCorrectorStepsWithFrictionMatchInExtension) { run_file_case(mono, 1, "conf_N500_contacts.txt"); }

TEST(ReferenceSteps, TwentyStepsWithFrictionMatchForBidisperseSpheresInShear)
{
    run_file_case(bidisperse, 0, "conf_N400_bidisperse14.txt");
}

TEST(ReferenceSteps, TwentyStepsWithFrictionMatchForBidisperseSpheresInExtension)
{
    run_file_case(bidisperse, 1, "conf_N400_bidisperse14.txt");
}

}  // namespace
