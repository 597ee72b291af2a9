// Known answers at t = 0: the stress of two N = 500 monodisperse configurations and of an
// N = 400 bidisperse one (a2/a1 = 1.4, with contacts), split by force origin, and the response
// functions, for both flows and every rate listed in tests/reference/t0_known_answers*.json,
// within the files' tolerance.  The bidisperse answers come from tests/reference/independent,
// written from physics.md alone.
#include "engine/model/units.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

namespace {

using test_support::tensor;

void check_file(const std::string& answers, const std::string& conf_name)
{
    const auto ref = test_support::load_json(answers);
    const double rtol = ref.at("tolerance").at("rtol").get<double>();
    const auto config = io::read_configuration(test_support::reference_path(conf_name));
    for (const auto& c : ref.at("cases")) {
        const std::string flow = c.at("flow");
        const double rate = c.at("rate_epsdot_over_epsdot0");
        SCOPED_TRACE(answers + " " + flow + " rate " + std::to_string(rate));
        auto sim = test_support::make_simulation(
            test_support::reference_scene(flow == "shear" ? model::FlowType::shear : model::FlowType::extension, rate),
            config);
        sim->program->evaluate(sim->world);
        const auto& st = sim->world.stress;
        const auto& s = c.at("stress_over_eta0_epsdot");
        const Eigen::Matrix3d total = model::stress_in_eta0_epsdot(st.total());
        const double tol = rtol * tensor(s.at("total")).cwiseAbs().maxCoeff();
        EXPECT_LE((total - tensor(s.at("total"))).cwiseAbs().maxCoeff(), tol);
        EXPECT_LE((model::stress_in_eta0_epsdot(st.hydrodynamic) - tensor(s.at("hydrodynamic"))).cwiseAbs().maxCoeff(), tol);
        EXPECT_LE((model::stress_in_eta0_epsdot(st.repulsive) - tensor(s.at("repulsive"))).cwiseAbs().maxCoeff(), tol);
        EXPECT_LE((model::stress_in_eta0_epsdot(st.contact) - tensor(s.at("contact"))).cwiseAbs().maxCoeff(), tol);
        const auto r = model::response_functions(total, sim->world.flow);
        EXPECT_NEAR(r.kappa, c.at("kappa").get<double>(), tol);
        EXPECT_NEAR(r.lambda0, c.at("lambda0").get<double>(), tol);
        EXPECT_NEAR(r.lambda3, c.at("lambda3").get<double>(), tol);
        EXPECT_NEAR(r.pressure, c.at("p").get<double>(), tol);
        EXPECT_NEAR(r.angle * 180 / model::pi, c.at("phi_deg").get<double>(), 1e-6);
    }
}

TEST(ReferenceT0, ContactFreeConfigurationMatchesKnownStresses)
{
    check_file("t0_known_answers.json", "conf_N500_phi054.txt");
}

TEST(ReferenceT0, ConfigurationWithContactsMatchesKnownStresses)
{
    check_file("t0_known_answers_contacts.json", "conf_N500_contacts.txt");
}

TEST(ReferenceT0, BidisperseConfigurationWithContactsMatchesKnownStresses)
{
    check_file("t0_known_answers_bidisperse.json", "conf_N400_bidisperse14.txt");
}

}  // namespace
