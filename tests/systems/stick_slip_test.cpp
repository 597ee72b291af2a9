// stick_slip_test.cpp: the stick-slip iteration of the implicit springs (physics.md 8.5).
// - the stiffness of a sliding contact across its direction against finite differences of the
//   force at the cone's edge, and its blocks against the product Bt^T (Q - t t^T) Bt;
// - one pass of the iteration on a single contact: a trial inside the cone sticks, one beyond it
//   slides along the trial, one that passed through the cone from a sliding spring sticks first;
// - a doublet in shear that sticks, turns and starts to slide where the rigid doublet's
//   tangential force reaches mu times its normal one, at kt M_t dt = 10, 100 and 1000; sliding, its
//   spring force is mu f_n along the rigid force and its slip that of the drag alone;
// - the step's order: that doublet's pair vector and spring direction at strain 0.8 against dt,
//   second order with and without the iteration.
#include "systems/shared/contact_stiffness.hpp"
#include "systems/stick_slip.hpp"
#include "tests/support/doublet.hpp"
#include "tests/support/reference_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using model::FlowType;
using Vec3 = Eigen::Vector3d;
using Vec12 = systems::stiffness::Vec12;

// The slip velocity Bt v of the generalised velocity v = (U_i, Omega_i, U_j, Omega_j).
Vec3 slip_of(const Vec12& v, const Vec3& n, double ai, double aj)
{
    const Vec3 du = v.segment<3>(6) - v.segment<3>(0);
    return du - n.dot(du) * n + n.cross(ai * v.segment<3>(3) + aj * v.segment<3>(9));
}

}  // namespace

// The force at the cone's edge, F(xi) = f_edge xi / |xi| on i, moves with the slip as
// (f_edge / |xi|) (Q - t t^T) Bt v: the load -K v of the sliding stiffness, to O(eps^2).
TEST(StickSlip, SlidingStiffnessIsTheDerivativeOfTheForceAtTheConesEdge)
{
    const double ai = 1.0, aj = 1.4, f_edge = 0.37, c = 0.1;
    const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
    Vec3 xi = Vec3(1.0, 0.2, -0.4);
    xi -= n.dot(xi) * n;
    const Vec3 t = xi.normalized();
    const double k_across = f_edge / xi.norm();
    Vec12 v;
    v << 0.3, -1.2, 0.5, 0.7, 0.1, -0.9, -0.4, 0.8, 1.1, -0.2, 0.6, 0.3;
    const auto edge_force = [&](const Vec3& x) { return Vec3(f_edge * x / x.norm()); };
    const double eps = 1e-5;
    const Vec3 fd = (edge_force(xi + eps * c * slip_of(v, n, ai, aj)) - edge_force(xi - eps * c * slip_of(v, n, ai, aj))) / (2 * eps);
    const Vec12 load = systems::stiffness::apply(0.0, k_across, ai, aj, n, v, t);   // K v
    EXPECT_LT((fd - (-c * load.head<3>())).norm(), 1e-7 * fd.norm());
    // Across the direction only: a slip along t leaves the force unchanged.
    Vec12 along = Vec12::Zero();
    along.segment<3>(6) = t;
    EXPECT_LT(systems::stiffness::apply(0.0, k_across, ai, aj, n, along, t).norm(), 1e-15);

    // The blocks against Bt^T (Q - t t^T) Bt, with Bt = (-Q, a_i [n]x, Q, a_j [n]x).
    using model::resistance::cross_matrix;
    const Eigen::Matrix3d q = Eigen::Matrix3d::Identity() - n * n.transpose(), nx = cross_matrix(n);
    Eigen::Matrix<double, 3, 12> bt;
    bt << -q, ai * nx, q, aj * nx;
    const Eigen::Matrix<double, 12, 12> k = k_across * bt.transpose() * (q - t * t.transpose()) * bt;
    const double kn_e = 2.5;
    using model::resistance::ii;
    using model::resistance::ij;
    using model::resistance::jj;
    const Eigen::Matrix<double, 6, 6> pn = [&] {
        Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
        m.topLeftCorner<3, 3>() = kn_e * n * n.transpose();
        return m;
    }();
    EXPECT_LT((systems::stiffness::block(kn_e, k_across, ai, aj, n, ii, t) - pn - k.topLeftCorner<6, 6>()).norm(), 1e-14);
    EXPECT_LT((systems::stiffness::block(kn_e, k_across, ai, aj, n, jj, t) - pn - k.bottomRightCorner<6, 6>()).norm(), 1e-14);
    EXPECT_LT((systems::stiffness::block(kn_e, k_across, ai, aj, n, ij, t) + pn - k.topRightCorner<6, 6>()).norm(), 1e-14);
    // With no direction the general blocks are the sticking ones, bit for bit (a contact's block
    // depends on its own state alone: the re-solves assemble only the contacts that changed).
    for (const int ab : {ii, ij, jj})
        EXPECT_TRUE((systems::stiffness::block(kn_e, 0.8, ai, aj, n, ab, Vec3::Zero()).array() ==
                     systems::stiffness::block(kn_e, 0.8, ai, aj, n, ab).array()).all());
}

namespace {

// One pass of the iteration's predictor stage on a contact (n = e_z, mu f_n / kt = 0.02 a) whose
// spring starts at `xi0` (sliding or not) and whose solve gave j the velocity `slip` for `dt`.
struct Pass {
    bool sliding;
    Vec3 spring, direction;
    double stiffness;
    std::size_t changes;
};

Pass one_pass(const Vec3& xi0, bool sliding0, const Vec3& slip, double dt)
{
    auto scene = test_support::reference_scene(FlowType::shear, 0.05);
    scene.physics.repulsion = false;
    auto sim = test_support::make_simulation(scene, test_support::two_spheres({15, 15, 15}, 1.0, {15, 15, 16.99}, 1.0));
    auto& w = sim->world;
    w.flow.grad_u.setZero();
    w.flow.omega_inf.setZero();
    w.pairs.xi.col(0) = xi0;
    w.pairs.sliding[0] = sliding0;
    w.particles.velocity_na.setZero();
    w.particles.omega_na.setZero();
    w.particles.velocity_na.col(1) = slip;
    w.integrator.dt_pending = dt;
    model::ContactLaw law;
    law.kn = *scene.physics.kn;
    law.kt = *scene.physics.kt;
    const std::size_t changes = systems::StickSlip{law, false}(w);
    const auto& trial = w.contact_trial;
    return {trial.sliding[0] != 0, trial.spring.col(0), trial.direction.col(0), trial.stiffness[0], changes};
}

}  // namespace

TEST(StickSlip, OnePassSticksInsideTheConeSlidesBeyondItAndSticksFirstWhenTheSlipPassedThrough)
{
    const double edge = 1e4 * 0.01 / 5e3;   // mu f_n / kt, f_n = kn (0.01)
    const double k_t = 5e3;                  // kt abar
    // A sticking spring whose trial stays inside the cone: no change, its own spring.
    Pass p = one_pass(Vec3(0.5 * edge, 0, 0), false, Vec3(0.2 * edge, 0, 0), 1.0);
    EXPECT_FALSE(p.sliding);
    EXPECT_EQ(p.changes, 0u);
    EXPECT_NEAR((p.spring - Vec3(0.5 * edge, 0, 0)).norm(), 0, 1e-15);
    // Beyond the cone: slides along the trial (1.2, 0.3) edge; the force at the edge, less what the
    // solve's stiffness across t carries, is the spring; stiffness f_edge / |xi| across t.
    const Vec3 slip(0.4 * edge, 0.3 * edge, 0);
    p = one_pass(Vec3(0.8 * edge, 0, 0), false, slip, 1.0);
    const Vec3 trial(1.2 * edge, 0.3 * edge, 0);
    const Vec3 t = trial.normalized();
    EXPECT_TRUE(p.sliding);
    EXPECT_EQ(p.changes, 1u);
    EXPECT_NEAR((p.direction - t).norm(), 0, 1e-12);
    const double ratio = edge / trial.norm();
    EXPECT_NEAR(p.stiffness, k_t * ratio, 1e-9 * k_t);
    const Vec3 across = slip - t.dot(slip) * t;
    EXPECT_NEAR((p.spring - ratio * (trial - across)).norm(), 0, 1e-12 * edge);
    // The spring's force with the solve's stiffness at the same velocities is the edge force.
    EXPECT_NEAR((k_t * p.spring + p.stiffness * across - k_t * edge * t).norm(), 0, 1e-9 * k_t * edge);
    // A sliding spring at the +x edge whose trial passed through the cone to beyond -x: sticks at
    // its edge, from where the next solve, with the stiffness, decides.
    p = one_pass(Vec3(edge, 0, 0), true, Vec3(-3 * edge, 0, 0), 1.0);
    EXPECT_FALSE(p.sliding);
    EXPECT_EQ(p.changes, 1u);
    EXPECT_NEAR((p.spring - Vec3(edge, 0, 0)).norm(), 0, 1e-15);
    // Sliding on along its spring: slides, unchanged within the turn tolerance.
    p = one_pass(Vec3(edge, 0, 0), true, Vec3(2 * edge, 0.01 * edge, 0), 1.0);
    EXPECT_TRUE(p.sliding);
    EXPECT_EQ(p.changes, 0u);
}

namespace {

// The rigid doublet's tangential over normal contact force at its current normal (shear).
double rigid_ratio(const test_support::Doublet& d)
{
    const auto& w = d.sim->world;
    const Vec3 n = w.pairs.normal.col(0);
    return d.rigid_force().norm() / (0.5 * w.pairs.distance[0] * std::abs(n.dot(w.flow.grad_u * n)));
}

}  // namespace

// In shear a doublet at 144 degrees (ratio 0.19) turns with the vorticity through the compressional
// axis; the rigid ratio (4/7)|cot 2 theta| reaches mu = 0.3 at 121 degrees, where it must start to
// slide.  With the iteration, at kt M_t dt = 10, 100 and 1000 (dt = 1e-3): sticking, the spring is the
// rigid force; the state is the rigid doublet's wherever the ratio is 5 % from mu; sliding, the
// spring force is mu f_n along the rigid force and the relative slip that of the drag alone,
// s_inf - (7/2) f_t (physics.md 8.5: M_t = 7/2 without the dashpot's tangential part).
TEST(StickSlip, ADoubletSticksThenSlidesWhereTheRigidForceReachesTheCoulombLimit)
{
    const double mu = 0.3;
    for (const double z : {10.0, 100.0, 1000.0}) {
        SCOPED_TRACE("kt M_t dt = " + std::to_string(z));
        test_support::Doublet d(FlowType::shear, 0.8 * M_PI, z, 1e-3, model::ContactIntegrator::implicit_springs,
                                [mu](io::Scene& s) {
                                    s.physics.mu_static = s.physics.mu_dynamic = mu;
                                    s.numerics.solver = model::Solver::direct;
                                    s.numerics.stick_slip_iterations = 5;
                                });
        auto& w = d.sim->world;
        int slides = 0, wrong = 0;
        double worst_stick = 0, worst_slide = 0, worst_slip = 0;
        for (int k = 0; k < 1000 && w.pairs.contact[0]; ++k) {
            d.sim->program->step(w);
            const double ratio = rigid_ratio(d);
            const Vec3 rigid = d.rigid_force();
            const double fn = w.interactions.spring_normal[0];
            const bool sliding = w.pairs.sliding[0] != 0;
            if (std::abs(ratio / mu - 1) > 0.05 && sliding != (ratio > mu)) ++wrong;
            if (!sliding) {
                if (k > 10) worst_stick = std::max(worst_stick, (d.spring_force() - rigid).norm() / (mu * fn));
                continue;
            }
            ++slides;
            worst_slide = std::max(worst_slide, (d.spring_force() - mu * fn * rigid.normalized()).norm() / (mu * fn));
            // The state's own solve: the slip of the drag alone under the spring force.
            d.sim->program->evaluate(w);
            const Vec3 n = w.pairs.normal.col(0), r = w.pairs.r.col(0);
            const Vec3 du = w.flow.grad_u * r + w.particles.velocity_na.col(1) - w.particles.velocity_na.col(0);
            const Vec3 s = du - n.dot(du) * n +
                           n.cross(2 * w.flow.omega_inf + w.particles.omega_na.col(0) + w.particles.omega_na.col(1));
            const Vec3 lr = w.flow.grad_u * r;
            const Vec3 s_inf = lr - n.dot(lr) * n + n.cross(2 * w.flow.omega_inf);
            worst_slip = std::max(worst_slip, (s - (s_inf + 3.5 * d.spring_force())).norm() / s_inf.norm());
        }
        EXPECT_GT(slides, 100) << "the doublet did not slide";
        EXPECT_EQ(wrong, 0) << "steps whose state is not the rigid doublet's (5 % from the limit)";
        EXPECT_LT(worst_stick, 2e-2);
        EXPECT_LT(worst_slide, 1e-9);
        EXPECT_LT(worst_slip, 1e-6);
    }
}

namespace {

// The doublet of the test above at a fixed stiffness (kt M_t = 1e4) run to strain 0.8, through
// sticking and into sliding, with the fixed step dt: the pair vector and the spring at the end.
struct DoubletEnd {
    Vec3 r, xi;
};

DoubletEnd doublet_at_strain(double dt, int iterations)
{
    constexpr double kt_mt = 1e4, strain = 0.8;
    test_support::Doublet d(FlowType::shear, 0.8 * M_PI, kt_mt * dt, dt, model::ContactIntegrator::implicit_springs,
                            [iterations](io::Scene& s) {
                                s.physics.mu_static = s.physics.mu_dynamic = 0.3;
                                s.numerics.solver = model::Solver::direct;
                                s.numerics.stick_slip_iterations = iterations;
                            });
    auto& w = d.sim->world;
    const long steps = std::lround(strain / dt);
    for (long k = 0; k < steps; ++k) d.sim->program->step(w);
    EXPECT_TRUE(w.pairs.contact[0]);
    EXPECT_TRUE(w.pairs.sliding[0]) << "the doublet slides by strain 0.8";
    return {w.pairs.r.col(0), w.pairs.xi.col(0)};
}

// Least-squares slope of log e against log dt.
double order_of(const std::vector<double>& dts, const std::vector<double>& errors)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double m = static_cast<double>(dts.size());
    for (std::size_t k = 0; k < dts.size(); ++k) {
        const double x = std::log(dts[k]), y = std::log(errors[k]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

}  // namespace

// The step's order, measured: the doublet's pair vector and spring at strain 0.8 (stuck, turned,
// then sliding) against a step 32 times finer than the finest, for kt M_t dt from 40 down to 5.
// The pair vector and the spring's direction converge at second order with the iteration and
// without it (measured 2.07 without, 2.08 with).  The spring's length, mu f_n / kt while it slides,
// follows the overlap, whose stiff normal spring (kn M_n dt >> 1) the corrector's trapezoidal
// weight relaxes without an order in this range: it stays within 4e-4 of the reference's.
TEST(StickSlip, TheStepIsSecondOrderInDtThroughStickAndSlip)
{
    const std::vector<double> dts = {4e-3, 2e-3, 1e-3, 5e-4};
    for (const int iterations : {8, 0}) {
        SCOPED_TRACE("stick_slip_iterations = " + std::to_string(iterations));
        const DoubletEnd ref = doublet_at_strain(dts.back() / 32, iterations);
        std::vector<double> er, eangle;
        for (const double dt : dts) {
            const DoubletEnd e = doublet_at_strain(dt, iterations);
            er.push_back((e.r - ref.r).norm());
            eangle.push_back(e.xi.normalized().cross(ref.xi.normalized()).norm());
            const double length = std::abs(e.xi.norm() / ref.xi.norm() - 1);
            std::printf("iterations %d  dt %.1e  |r - r_ref| %.3e  spring angle %.3e  length %.3e\n", iterations, dt,
                        er.back(), eangle.back(), length);
            EXPECT_LT(length, 4e-4) << "dt " << dt;
        }
        const double pr = order_of(dts, er), pangle = order_of(dts, eangle);
        std::printf("iterations %d: order %.2f (pair vector), %.2f (spring direction)\n", iterations, pr, pangle);
        EXPECT_GT(pr, 1.8);
        EXPECT_GT(pangle, 1.8);
    }
}
