// response_functions_test.cpp: the response functions of physics.md 10 (worked examples A
// and B, rotation invariance, the Newtonian limit of 13.2, the projection tensors) and the
// imposed flows of physics.md 2 (make_shear_flow, make_extension_flow, decompose_flow).
#include "engine/model/flow_setup.hpp"
#include "engine/model/units.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace {

using components::Flow;
using components::ResponseFunctions;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double pi = 3.14159265358979323846;

double contract(const Matrix3d& a, const Matrix3d& b) { return (a.array() * b.array()).sum(); }
Matrix3d dyad(const Vector3d& a, const Vector3d& b) { return a * b.transpose(); }

// Stress given in some unit with eta0 = 1: response_functions wants sigma/(eta0 eps_dot).
ResponseFunctions respond(const Matrix3d& sigma, const Flow& flow)
{
    return model::response_functions(sigma / flow.eps_dot, flow);
}

Matrix3d random_rotation(std::mt19937& rng)
{
    std::normal_distribution<double> normal;
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    return q.normalized().toRotationMatrix();
}

Matrix3d example_a_stress()
{
    Matrix3d s;
    s << -30, 40, 0, 40, -25, 0, 0, 0, -20;
    return s;
}

Matrix3d example_b_gradient()
{
    Matrix3d l;
    l << 1.532088886238, 2.285575219373, 0, 0.285575219373, -1.532088886238, 0, 0, 0, 0;
    return l;
}

Matrix3d example_b_stress()
{
    Matrix3d s;
    s << 0.295772642412, 5.934848763136, 0, 5.934848763136, -26.295772642412, 0, 0, 0, -4;
    return s;
}

// ---------------------------------------------------------------- flows (section 2)

TEST(ShearFlow, IsUxEqualsYWithTheEigenframeOfSection2)
{
    const Flow f = model::make_shear_flow();
    const double s = std::sqrt(0.5);
    Matrix3d l = Matrix3d::Zero();
    l(0, 1) = 1;
    EXPECT_LT((f.grad_u - l).norm(), 1e-15);
    EXPECT_LT((f.strain_rate - 0.5 * (l + l.transpose())).norm(), 1e-15);
    EXPECT_LT((f.d1 - Vector3d(s, s, 0)).norm(), 1e-15);
    EXPECT_LT((f.d2 - Vector3d(-s, s, 0)).norm(), 1e-15);
    EXPECT_LT((f.d3 - Vector3d::UnitZ()).norm(), 1e-15);
    EXPECT_LT((f.omega_inf - Vector3d(0, 0, -0.5)).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(f.eps_dot, 0.5);
    EXPECT_DOUBLE_EQ(f.beta3, 1.0);
    // W x = Omega x x for any x; curl u = -2 eps_dot beta3 d3
    const Matrix3d w = 0.5 * (l - l.transpose());
    for (const Vector3d& x : {Vector3d(1, 2, 3), Vector3d(-0.3, 0.7, 0.1)})
        EXPECT_LT((w * x - f.omega_inf.cross(x)).norm(), 1e-15);
    EXPECT_LT((2 * f.omega_inf - (-2 * f.eps_dot * f.beta3 * f.d3)).norm(), 1e-15);
}

TEST(ExtensionFlow, IsPlanarExtensionAlongXWithoutVorticity)
{
    const Flow f = model::make_extension_flow();
    const Matrix3d l = Eigen::Vector3d(0.5, -0.5, 0).asDiagonal();
    EXPECT_LT((f.grad_u - l).norm(), 1e-15);
    EXPECT_LT((f.strain_rate - l).norm(), 1e-15);
    EXPECT_LT(f.omega_inf.norm(), 1e-15);
    EXPECT_LT((f.d1 - Vector3d::UnitX()).norm(), 1e-15);
    EXPECT_LT((f.d2 - Vector3d::UnitY()).norm(), 1e-15);
    EXPECT_LT((f.d3 - Vector3d::UnitZ()).norm(), 1e-15);
    EXPECT_DOUBLE_EQ(f.eps_dot, 0.5);
    EXPECT_DOUBLE_EQ(f.beta3, 0.0);
}

// The frame of section 2 is fixed up to the joint sign (d1, d2) -> (-d1, -d2), which leaves
// L, d3 and every projection tensor unchanged.
void expect_same_frame(const Flow& a, const Flow& b, double tol)
{
    const double sign = a.d1.dot(b.d1) < 0 ? -1.0 : 1.0;
    EXPECT_LT((a.d1 - sign * b.d1).norm(), tol) << a.d1.transpose() << " vs " << b.d1.transpose();
    EXPECT_LT((a.d2 - sign * b.d2).norm(), tol) << a.d2.transpose() << " vs " << b.d2.transpose();
    EXPECT_LT((a.d3 - b.d3).norm(), tol) << a.d3.transpose() << " vs " << b.d3.transpose();
    EXPECT_NEAR(a.eps_dot, b.eps_dot, tol);
    EXPECT_NEAR(a.beta3, b.beta3, tol);
    EXPECT_LT((a.grad_u - b.grad_u).norm(), tol);
    EXPECT_LT((a.strain_rate - b.strain_rate).norm(), tol);
    EXPECT_LT((a.omega_inf - b.omega_inf).norm(), tol);
}

TEST(DecomposeFlow, RecoversTheFrameOfTheShearAndExtensionFlows)
{
    for (const Flow& f : {model::make_shear_flow(), model::make_extension_flow()}) {
        const Flow d = model::decompose_flow(f.grad_u);
        expect_same_frame(d, f, 1e-13);
        // sign rules: beta3 = d1.L.d2/eps_dot >= 0, d3 = d1 x d2 = +z when beta3 = 0
        EXPECT_GE(d.beta3, 0.0);
        EXPECT_NEAR(d.d1.dot(f.grad_u * d.d2) / d.eps_dot, d.beta3, 1e-14);
        EXPECT_LT((d.d1.cross(d.d2) - d.d3).norm(), 1e-14);
        EXPECT_GT(d.d3.z(), 0.0);
    }
}

TEST(DecomposeFlow, ReturnsExactlyTheFrameBuiltByTheFlowFactories)
{
    // Stricter than the physics needs (the joint sign of d1, d2 is free), but the frames
    // used for the output should not depend on the path by which the flow was built.
    for (const Flow& f : {model::make_shear_flow(), model::make_extension_flow()}) {
        const Flow d = model::decompose_flow(f.grad_u);
        EXPECT_LT((d.d1 - f.d1).norm(), 1e-13) << d.d1.transpose();
        EXPECT_LT((d.d2 - f.d2).norm(), 1e-13) << d.d2.transpose();
    }
}

TEST(DecomposeFlow, RecoversTheRateAndVorticityParameterOfAnyPlanarFlow)
{
    std::mt19937 rng(7);
    for (double beta3 : {0.0, 0.25, 0.5, 1.0}) {
        for (int trial = 0; trial < 5; ++trial) {
            const Matrix3d q = random_rotation(rng);
            const Flow made = model::make_planar_flow(q.col(0), q.col(1), 1.7, beta3);
            const Flow d = model::decompose_flow(made.grad_u);
            EXPECT_NEAR(d.eps_dot, 1.7, 1e-13);
            EXPECT_NEAR(d.beta3, beta3, 1e-13);
            EXPECT_LT((d.omega_inf - made.omega_inf).norm(), 1e-13);
            if (beta3 > 0) expect_same_frame(d, made, 1e-12);
        }
    }
}

// ---------------------------------------------------------------- projection tensors

TEST(ProjectionTensors, AreMutuallyOrthogonalTracelessWithTheStatedNorms)
{
    std::mt19937 rng(11);
    const Matrix3d q = random_rotation(rng);
    for (const Flow& f : {model::make_shear_flow(), model::make_extension_flow(),
                          model::decompose_flow(example_b_gradient()),
                          model::make_planar_flow(q.col(0), q.col(1), 1.0, 0.3)}) {
        ASSERT_NEAR(f.d1.dot(f.d2), 0.0, 1e-14);
        ASSERT_LT((f.d1.cross(f.d2) - f.d3).norm(), 1e-14);
        const Matrix3d dh = dyad(f.d1, f.d1) - dyad(f.d2, f.d2);
        const Matrix3d eh = -0.5 * (dyad(f.d1, f.d1) + dyad(f.d2, f.d2)) + dyad(f.d3, f.d3);
        const Matrix3d gh = dyad(f.d1, f.d2) + dyad(f.d2, f.d1);
        const Matrix3d id = Matrix3d::Identity();
        EXPECT_NEAR(contract(dh, dh), 2.0, 1e-14);
        EXPECT_NEAR(contract(eh, eh), 1.5, 1e-14);
        EXPECT_NEAR(contract(gh, gh), 2.0, 1e-14);
        EXPECT_NEAR(contract(dh, eh), 0.0, 1e-14);
        EXPECT_NEAR(contract(dh, gh), 0.0, 1e-14);
        EXPECT_NEAR(contract(eh, gh), 0.0, 1e-14);
        EXPECT_NEAR(contract(dh, id), 0.0, 1e-14);
        EXPECT_NEAR(contract(eh, id), 0.0, 1e-14);
        EXPECT_NEAR(contract(gh, id), 0.0, 1e-14);
        // D-hat is D / eps_dot
        EXPECT_LT((dh - f.strain_rate / f.eps_dot).norm(), 1e-12);
        // sigma = -p I + eps_dot (kappa D + lambda0 E + lambda3 G3) is recovered
        const Matrix3d sigma = -1.3 * id + f.eps_dot * (2.1 * dh - 0.4 * eh + 0.7 * gh);
        const ResponseFunctions r = respond(sigma, f);
        EXPECT_NEAR(r.pressure * f.eps_dot, 1.3, 1e-12);
        EXPECT_NEAR(r.kappa, 2.1, 1e-12);
        EXPECT_NEAR(r.lambda0, -0.4, 1e-12);
        EXPECT_NEAR(r.lambda3, 0.7, 1e-12);
        EXPECT_NEAR(r.sigma_d1d3, 0.0, 1e-12);
        EXPECT_NEAR(r.sigma_d2d3, 0.0, 1e-12);
    }
}

// ---------------------------------------------------------------- worked examples

TEST(ResponseFunctions, ReproduceWorkedExampleAOfSection10)
{
    Matrix3d l = Matrix3d::Zero();
    l(0, 1) = 1;
    const Flow f = model::decompose_flow(l);
    EXPECT_NEAR(f.eps_dot, 0.5, 1e-14);
    EXPECT_NEAR(f.beta3, 1.0, 1e-14);
    const ResponseFunctions r = respond(example_a_stress(), f);
    // pressure comes back in units of eta0 eps_dot
    EXPECT_NEAR(r.pressure * f.eps_dot, 25.0, 1e-12);
    EXPECT_NEAR(r.kappa, 80.0, 1e-12);
    EXPECT_NEAR(r.lambda0, 10.0, 1e-12);
    EXPECT_NEAR(r.lambda3, 5.0, 1e-12);
    EXPECT_NEAR(r.angle, 0.0312094050, 1e-10);
    EXPECT_NEAR(r.angle * 180 / pi, 1.78816719, 1e-8);
    EXPECT_NEAR(r.angle, std::atan(r.lambda3 / (r.kappa + std::hypot(r.kappa, r.lambda3))), 1e-15);
    EXPECT_NEAR(r.sigma_d1d3, 0.0, 1e-14);
    EXPECT_NEAR(r.sigma_d2d3, 0.0, 1e-14);
    const model::ShearFunctions sf = model::shear_functions(r);
    EXPECT_NEAR(sf.viscosity, 40.0, 1e-12);                 // eta = sigma_xy/gamma_dot
    EXPECT_NEAR(sf.n1 * f.eps_dot, -5.0, 1e-12);            // N1 in eta0 eps_dot
    EXPECT_NEAR(sf.n2 * f.eps_dot, -5.0, 1e-12);
    const Matrix3d s = example_a_stress();
    EXPECT_NEAR(sf.n1 * f.eps_dot, s(0, 0) - s(1, 1), 1e-12);
    EXPECT_NEAR(sf.n2 * f.eps_dot, s(1, 1) - s(2, 2), 1e-12);
    EXPECT_NEAR(-sf.n1 * f.eps_dot / (4 * f.eps_dot * r.kappa), 0.03125, 1e-14);
}

TEST(ResponseFunctions, ReproduceWorkedExampleBOfSection10)
{
    const double c20 = std::cos(20 * pi / 180), s20 = std::sin(20 * pi / 180);
    const Flow built = model::make_planar_flow(Vector3d(c20, s20, 0), Vector3d(-s20, c20, 0), 2.0, 0.5);
    EXPECT_LT((built.grad_u - example_b_gradient()).cwiseAbs().maxCoeff(), 1e-11);
    const Flow f = model::decompose_flow(example_b_gradient());
    EXPECT_NEAR(f.eps_dot, 2.0, 1e-11);
    EXPECT_NEAR(f.beta3, 0.5, 1e-11);
    expect_same_frame(f, built, 1e-11);
    const ResponseFunctions r = respond(example_b_stress(), f);
    EXPECT_NEAR(r.pressure * f.eps_dot, 10.0, 1e-10);
    EXPECT_NEAR(r.kappa, 7.0, 1e-10);
    EXPECT_NEAR(r.lambda0, 3.0, 1e-10);
    EXPECT_NEAR(r.lambda3, -2.0, 1e-10);
    EXPECT_NEAR(r.angle, -0.1391498295, 1e-10);
    EXPECT_NEAR(r.angle * 180 / pi, -7.97269795, 1e-8);
    EXPECT_NEAR(r.sigma_d1d3, 0.0, 1e-12);
    EXPECT_NEAR(r.sigma_d2d3, 0.0, 1e-12);
    // the given stress is the representation with these numbers
    const Matrix3d dh = dyad(f.d1, f.d1) - dyad(f.d2, f.d2);
    const Matrix3d eh = -0.5 * (dyad(f.d1, f.d1) + dyad(f.d2, f.d2)) + dyad(f.d3, f.d3);
    const Matrix3d gh = dyad(f.d1, f.d2) + dyad(f.d2, f.d1);
    const Matrix3d sigma = -10.0 * Matrix3d::Identity() + 2.0 * (7.0 * dh + 3.0 * eh - 2.0 * gh);
    EXPECT_LT((sigma - example_b_stress()).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(ResponseFunctions, AreInvariantUnderRotatingTheFlowAndTheStress)
{
    std::mt19937 rng(3);
    Matrix3d la = Matrix3d::Zero();
    la(0, 1) = 1;
    const std::array<std::pair<Matrix3d, Matrix3d>, 2> cases = {
        {{la, example_a_stress()}, {example_b_gradient(), example_b_stress()}}};
    for (const auto& [l, sigma] : cases) {
        const Flow f0 = model::decompose_flow(l);
        const ResponseFunctions r0 = respond(sigma, f0);
        for (int trial = 0; trial < 20; ++trial) {
            const Matrix3d q = random_rotation(rng);
            ASSERT_NEAR(q.determinant(), 1.0, 1e-12);
            const Flow f = model::decompose_flow(q * l * q.transpose());
            const ResponseFunctions r = respond(q * sigma * q.transpose(), f);
            EXPECT_NEAR(f.eps_dot, f0.eps_dot, 1e-12);
            EXPECT_NEAR(f.beta3, f0.beta3, 1e-12);
            EXPECT_NEAR(r.pressure, r0.pressure, 1e-10);
            EXPECT_NEAR(r.kappa, r0.kappa, 1e-10);
            EXPECT_NEAR(r.lambda0, r0.lambda0, 1e-10);
            EXPECT_NEAR(r.lambda3, r0.lambda3, 1e-10);
            EXPECT_NEAR(r.angle, r0.angle, 1e-12);
            EXPECT_NEAR(r.sigma_d1d3, 0.0, 1e-10);
            EXPECT_NEAR(r.sigma_d2d3, 0.0, 1e-10);
        }
    }
}

TEST(ResponseFunctions, InPureExtensionAreInvariantUnderRotationsAboutTheNeutralAxis)
{
    // With beta3 = 0 the sign of d2 is fixed by d3 = +z, so only rotations that keep z.
    std::mt19937 rng(5);
    const Flow f0 = model::make_extension_flow();
    Matrix3d sigma;
    sigma << 3.0, 0.4, 0, 0.4, -1.0, 0, 0, 0, 0.5;
    const ResponseFunctions r0 = respond(sigma, f0);
    for (int trial = 0; trial < 10; ++trial) {
        const double theta = std::uniform_real_distribution<double>(-pi, pi)(rng);
        const Matrix3d q = Eigen::AngleAxisd(theta, Vector3d::UnitZ()).toRotationMatrix();
        const Flow f = model::decompose_flow(q * f0.grad_u * q.transpose());
        EXPECT_NEAR(f.beta3, 0.0, 1e-14);
        EXPECT_GT(f.d3.z(), 0.0);
        const ResponseFunctions r = respond(q * sigma * q.transpose(), f);
        EXPECT_NEAR(r.pressure, r0.pressure, 1e-12);
        EXPECT_NEAR(r.kappa, r0.kappa, 1e-12);
        EXPECT_NEAR(r.lambda0, r0.lambda0, 1e-12);
        EXPECT_NEAR(r.lambda3, r0.lambda3, 1e-12);
        EXPECT_NEAR(r.angle, r0.angle, 1e-12);
    }
}

// ---------------------------------------------------------------- Newtonian limit (13.2)

TEST(ResponseFunctions, OfTheSolventAloneAreNewtonian)
{
    const Flow shear = model::make_shear_flow(), extension = model::make_extension_flow();
    ResponseFunctions r[2];
    int k = 0;
    for (const Flow& f : {shear, extension}) {
        const Matrix3d sigma = 2.0 * f.strain_rate;  // eta0 = 1
        r[k] = respond(sigma, f);
        EXPECT_NEAR(r[k].kappa, 2.0, 1e-14);
        EXPECT_NEAR(r[k].lambda0, 0.0, 1e-14);
        EXPECT_NEAR(r[k].lambda3, 0.0, 1e-14);
        EXPECT_NEAR(r[k].pressure, 0.0, 1e-14);
        EXPECT_NEAR(r[k].angle, 0.0, 1e-14);
        ++k;
    }
    EXPECT_NEAR(model::shear_functions(r[0]).viscosity, 1.0, 1e-14);
    EXPECT_NEAR(model::shear_functions(r[0]).n1, 0.0, 1e-14);
    EXPECT_NEAR(model::shear_functions(r[0]).n2, 0.0, 1e-14);
    EXPECT_NEAR(model::extensional_viscosity(r[1]), 4.0, 1e-14);
    EXPECT_NEAR(model::trouton_ratio(r[1].kappa, r[0].kappa), 4.0, 1e-14);
    // the same through the unit conversion of section 1: sigma_tilde = 2 D_tilde/(6 pi)
    const Matrix3d sigma_tilde = 2.0 * shear.strain_rate / (6 * pi);
    const ResponseFunctions rt = model::response_functions(model::stress_in_eta0_epsdot(sigma_tilde), shear);
    EXPECT_NEAR(rt.kappa, 2.0, 1e-13);
}

TEST(ResponseFunctions, AngleIsHalfTheAtan2OfLambda3AndKappa)
{
    const Flow f = model::make_shear_flow();
    const Matrix3d dh = dyad(f.d1, f.d1) - dyad(f.d2, f.d2);
    const Matrix3d gh = dyad(f.d1, f.d2) + dyad(f.d2, f.d1);
    for (double kappa : {3.0, -1.0})
        for (double lambda3 : {0.5, -2.0, 0.0}) {
            const ResponseFunctions r = respond(f.eps_dot * (kappa * dh + lambda3 * gh), f);
            EXPECT_NEAR(r.angle, 0.5 * std::atan2(lambda3, kappa), 1e-14);
            // the in-plane stress eigenvector of the larger eigenvalue is at angle phi from d1
            // towards d2
            const Vector3d e = std::cos(r.angle) * f.d1 + std::sin(r.angle) * f.d2;
            const Matrix3d s = kappa * dh + lambda3 * gh;
            const double rayleigh = e.dot(s * e);
            EXPECT_NEAR(rayleigh, std::hypot(kappa, lambda3), 1e-12) << kappa << " " << lambda3;
        }
}

}  // namespace

TEST(MixedFlow, HasItsVorticityParameterAndGivesBackTheResponseFunctionsOfAKnownStress)
{
    for (const double beta : {0.0, 0.25, 0.5, 0.75, 0.9, 0.99}) {
        SCOPED_TRACE("beta3 " + std::to_string(beta));
        const auto flow = model::make_mixed_flow(beta);
        // u = eps_dot (x + beta3 y, -beta3 x - y, 0): eigenvalues +-eps_dot sqrt(1 - beta3^2).
        Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
        expected << 0.5, 0.5 * beta, 0, -0.5 * beta, -0.5, 0, 0, 0, 0;
        EXPECT_LT((flow.grad_u - expected).cwiseAbs().maxCoeff(), 1e-15);
        const Eigen::EigenSolver<Eigen::Matrix3d> eig(flow.grad_u);
        EXPECT_NEAR(eig.eigenvalues().real().maxCoeff(), 0.5 * std::sqrt(1 - beta * beta), 1e-14);
        EXPECT_LT((flow.omega_inf - Eigen::Vector3d(0, 0, -0.5 * beta)).norm(), 1e-15);   // -eps_dot beta3 d3
        const auto back = model::decompose_flow(flow.grad_u);
        EXPECT_NEAR(back.beta3, beta, 1e-14);
        EXPECT_NEAR(back.eps_dot, 0.5, 1e-14);
        // sigma = -p I + eps_dot [kappa D + lambda0 E + lambda3 G3] in the recovered frame.
        const double kappa = 37.5, lambda0 = -4.25, lambda3 = 2.125, p = 61.0;
        const Eigen::Vector3d d1 = back.d1, d2 = back.d2, d3 = back.d3;
        const Eigen::Matrix3d dh = d1 * d1.transpose() - d2 * d2.transpose();
        const Eigen::Matrix3d eh = -0.5 * (d1 * d1.transpose() + d2 * d2.transpose()) + d3 * d3.transpose();
        const Eigen::Matrix3d g3 = d1 * d2.transpose() + d2 * d1.transpose();
        const Eigen::Matrix3d sigma = -p * Eigen::Matrix3d::Identity() + kappa * dh + lambda0 * eh + lambda3 * g3;
        const auto r = model::response_functions(sigma, back);
        EXPECT_NEAR(r.kappa, kappa, 1e-13);
        EXPECT_NEAR(r.lambda0, lambda0, 1e-13);
        EXPECT_NEAR(r.lambda3, lambda3, 1e-13);
        EXPECT_NEAR(r.pressure, p, 1e-13);
    }
}
