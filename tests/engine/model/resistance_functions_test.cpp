// resistance_functions_test.cpp: the pair resistance formulas of physics.md 4.3-4.7 against
// independent calculations: the reference tables of 4.4 (and the swapped labels), the exact
// null-space identities of 13.6, the symmetry and semi-definiteness of the pair and grand
// resistance matrices, the squeeze and shear modes (13.3, 13.4), two spheres on the extension
// axis (13.7) and label/frame invariance (13.13).  Hydrodynamic units (6 pi eta0 = a = 1).
#include "engine/model/resistance_functions.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

namespace rf = model::resistance;
using rf::Family;
using rf::Mat3;
using rf::PairCoefficients;
using rf::Vec3;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat17 = Eigen::Matrix<double, 17, 17>;

constexpr int II = rf::ii, IJ = rf::ij, JI = rf::ji, JJ = rf::jj;
constexpr double delta = 1e-3;

// The nine families in the order of the tables of 4.4.
struct NamedFamily {
    const char* name;
    Family PairCoefficients::*member;
    int parity;  // sign under n -> -n of the tensor the family multiplies (B, G: odd)
};
const std::array<NamedFamily, 9> families = {{
    {"XA", &PairCoefficients::xa, +1},
    {"YA", &PairCoefficients::ya, +1},
    {"YB", &PairCoefficients::yb, -1},
    {"YC", &PairCoefficients::yc, +1},
    {"XG", &PairCoefficients::xg, -1},
    {"YG", &PairCoefficients::yg, -1},
    {"YH", &PairCoefficients::yh, +1},
    {"XM", &PairCoefficients::xm, +1},
    {"YM", &PairCoefficients::ym, +1},
}};

// Reference values of physics.md 4.4 (order ii, ij, ji, jj), families in the order above.
struct ReferenceRow {
    double ai, aj;
    std::array<Family, 9> values;
    double tolerance;
};

const std::array<ReferenceRow, 3> reference_rows = {{
    {1.0, 1.0,
     {{{.25, -.25, -.25, .25},
       {1. / 6, -1. / 6, -1. / 6, 1. / 6},
       {-1. / 6, 1. / 6, -1. / 6, 1. / 6},
       {4. / 15, 1. / 15, 1. / 15, 4. / 15},
       {.25, -.25, .25, -.25},
       {1. / 12, -1. / 12, 1. / 12, -1. / 12},
       {1. / 30, 2. / 15, 2. / 15, 1. / 30},
       {1. / 6, 1. / 6, 1. / 6, 1. / 6},
       {2. / 15, 1. / 30, 1. / 30, 2. / 15}}},
     1e-15},
    {1.0, 1.2,
     {{{.270473, -.270473, -.270473, .270473},
       {.182720, -.182720, -.182720, .182720},
       {-.171901, .171901, -.230083, .230083},
       {.290909, .087273, .087273, .418909},
       {.270473, -.270473, .324568, -.324568},
       {.096769, -.096769, .104222, -.104222},
       {.026446, .186446, .162645, .066645},
       {.180316, .216379, .216379, .259654},
       {.167092, .045800, .045800, .183489}}},
     5e-7 + 1e-12},
    {1.0, 1.4,
     {{{.283565, -.283565, -.283565, .283565},
       {.197685, -.197685, -.197685, .197685},
       {-.175, .175, -.299444, .299444},
       {.311111, .108889, .108889, .609778},
       {.283565, -.283565, .396991, -.396991},
       {.110185, -.110185, .127037, -.127037},
       {.019444, .245, .190556, .114333},
       {.189043, .264660, .264660, .370525},
       {.200926, .063519, .063519, .241370}}},
     5e-7 + 1e-12},
}};

const char* entry_name(int k)
{
    static const char* names[] = {"ii", "ij", "ji", "jj"};
    return names[k];
}

// Label swap i <-> j maps the entry ii -> jj, ij -> ji.
int swapped(int k) { return 3 - k; }

std::mt19937 rng(20240611);

double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
Vec3 random_vector() { return Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)); }
Vec3 random_unit() { return random_vector().normalized(); }
Vec12 random_velocities()
{
    Vec12 v;
    for (int k = 0; k < 12; ++k) v(k) = uniform(-1, 1);
    return v;
}
Mat3 random_strain()
{
    Mat3 m;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m(r, c) = uniform(-1, 1);
    Mat3 e = 0.5 * (m + m.transpose());
    e -= e.trace() / 3 * Mat3::Identity();
    return e;
}
Mat3 random_rotation()
{
    std::normal_distribution<double> normal;
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    return q.normalized().toRotationMatrix();
}

// Orthonormal basis (Frobenius) of the symmetric traceless tensors.
std::array<Mat3, 5> strain_basis()
{
    std::array<Mat3, 5> b;
    const double s2 = std::sqrt(2.0), s6 = std::sqrt(6.0);
    b[0] << 1, 0, 0, 0, -1, 0, 0, 0, 0;
    b[0] /= s2;
    b[1] << 1, 0, 0, 0, 1, 0, 0, 0, -2;
    b[1] /= s6;
    b[2] << 0, 1, 0, 1, 0, 0, 0, 0, 0;
    b[2] /= s2;
    b[3] << 0, 0, 1, 0, 0, 0, 1, 0, 0;
    b[3] /= s2;
    b[4] << 0, 0, 0, 0, 0, 1, 0, 1, 0;
    b[4] /= s2;
    return b;
}

double contract(const Mat3& a, const Mat3& b) { return (a.array() * b.array()).sum(); }

// 12x12 pair matrix [[R^ii, R^ij], [R^ji, R^jj]] with R^ji = (R^ij)^T.
Mat12 pair_matrix(const PairCoefficients& c, const Vec3& n, double zeta, double ell)
{
    Mat12 m;
    m.topLeftCorner<6, 6>() = rf::pair_block(c, II, n, zeta, ell);
    m.topRightCorner<6, 6>() = rf::pair_block(c, IJ, n, zeta, ell);
    m.bottomLeftCorner<6, 6>() = rf::pair_block(c, IJ, n, zeta, ell).transpose();
    m.bottomRightCorner<6, 6>() = rf::pair_block(c, JJ, n, zeta, ell);
    return m;
}

// Lubrication force/torque (F_i, T_i, F_j, T_j) of 4.5 for non-affine velocities v.
Vec12 pair_loads(const PairCoefficients& c, const Vec3& n, double zeta, double ell, const Vec12& v, const Mat3& e)
{
    return -pair_matrix(c, n, zeta, ell) * v + rf::strain_load(c, n, e, zeta, ell);
}

Mat3 pair_stresslet(const PairCoefficients& c, const Vec3& n, double zeta, double ell, const Vec12& v, const Mat3& e)
{
    return rf::stresslet_velocity(c, n, zeta, ell, v.segment<3>(0), v.segment<3>(3), v.segment<3>(6),
                                  v.segment<3>(9)) +
           rf::stresslet_strain(c, n, e, zeta, ell);
}

// Rigid motion of a pair with i at x_i = 0 and j at x_j = rho n: translation t, rotation
// omega about the point x0 (both spins omega).
Vec12 rigid_motion(const Vec3& n, double rho, const Vec3& t, const Vec3& omega, const Vec3& x0)
{
    Vec12 v;
    v.segment<3>(0) = t + omega.cross(Vec3::Zero() - x0);
    v.segment<3>(3) = omega;
    v.segment<3>(6) = t + omega.cross(rho * n - x0);
    v.segment<3>(9) = omega;
    return v;
}

const std::vector<double> betas = {1.0, 1.2, 1.4, 2.5, 0.7};

// ---------------------------------------------------------------- coefficient tables (13.5)

TEST(PairCoefficients, MatchTheReferenceTablesOfSection4_4)
{
    for (const auto& row : reference_rows) {
        const PairCoefficients c = rf::pair_coefficients(row.ai, row.aj);
        for (std::size_t f = 0; f < families.size(); ++f)
            for (int k = 0; k < 4; ++k)
                EXPECT_NEAR((c.*families[f].member)[k], row.values[f][k], row.tolerance)
                    << families[f].name << "_" << entry_name(k) << " for (" << row.ai << ", " << row.aj << ")";
    }
}

TEST(PairCoefficients, SwappedLabelsExchangeIiWithJjAndIjWithJiAndFlipTheOddFamilies)
{
    // pair_coefficients(aj, ai) describes the same pair with the labels exchanged: entry ii
    // of the new labels is entry jj of the old ones, ij is ji.  B and G multiply tensors
    // that are odd in n (n x v, E.n n), and n reverses with the labels, so they change sign.
    for (const auto& row : reference_rows) {
        const PairCoefficients c = rf::pair_coefficients(row.aj, row.ai);
        for (std::size_t f = 0; f < families.size(); ++f)
            for (int k = 0; k < 4; ++k)
                EXPECT_NEAR((c.*families[f].member)[k], families[f].parity * row.values[f][swapped(k)],
                            row.tolerance)
                    << families[f].name << "_" << entry_name(k) << " for swapped (" << row.aj << ", " << row.ai
                    << ")";
    }
    for (double ai : {1.0, 1.3}) {
        for (double beta : betas) {
            const double aj = ai * beta;
            const PairCoefficients c = rf::pair_coefficients(ai, aj), s = rf::pair_coefficients(aj, ai);
            for (const auto& fam : families)
                for (int k = 0; k < 4; ++k)
                    EXPECT_NEAR((s.*fam.member)[k], fam.parity * (c.*fam.member)[swapped(k)], 1e-14)
                        << fam.name << "_" << entry_name(k) << " beta " << beta;
        }
    }
}

TEST(PairCoefficients, ReducedRadiusSqueezeLawHoldsForXA)
{
    // 6 pi eta0 a X^A_ii zeta = 6 pi eta0 a*^2/(g + delta abar) with g = abar h.
    for (double ai : {1.0, 1.3}) {
        for (double beta : betas) {
            const double aj = ai * beta;
            const PairCoefficients c = rf::pair_coefficients(ai, aj);
            const double astar = ai * aj / (ai + aj), abar = (ai + aj) / 2;
            EXPECT_NEAR(c.xa[II], astar * astar / abar, 1e-14);
            EXPECT_NEAR(c.xa[JJ], c.xa[II], 1e-14);
            EXPECT_NEAR(c.xa[IJ], -c.xa[II], 1e-14);
            EXPECT_NEAR(c.xa[JI], -c.xa[II], 1e-14);
        }
    }
}

TEST(GapFunctions, AreTheRegularisedFunctionsOfSection4_2)
{
    EXPECT_NEAR(rf::gap_zeta(0.01, delta), 1 / 0.011, 1e-12);
    EXPECT_NEAR(rf::gap_ell(0.01, delta), std::log(1 / 0.011), 1e-14);
    EXPECT_NEAR(rf::gap_ell(0.5, delta), std::log(1 / 0.501), 1e-14);
    EXPECT_EQ(rf::gap_ell(0.999, delta), 0.0);
    EXPECT_EQ(rf::gap_ell(2.0, delta), 0.0);
    EXPECT_NEAR(rf::gap_zeta(0.0, delta), 1000.0, 1e-9);
}

// ---------------------------------------------------------------- null space (13.6)

TEST(PairCoefficients, SatisfyTheExactNullSpaceIdentitiesForEverySizeRatio)
{
    const double tol = 1e-13;
    for (double ai : {1.0, 1.3}) {
        for (double beta : betas) {
            SCOPED_TRACE("ai " + std::to_string(ai) + " beta " + std::to_string(beta));
            const double aj = ai * beta, rho = ai + aj;
            const PairCoefficients c = rf::pair_coefficients(ai, aj);
            // rigid translation
            EXPECT_NEAR(c.xa[II] + c.xa[IJ], 0, tol);
            EXPECT_NEAR(c.xa[JI] + c.xa[JJ], 0, tol);
            EXPECT_NEAR(c.ya[II] + c.ya[IJ], 0, tol);
            EXPECT_NEAR(c.ya[JI] + c.ya[JJ], 0, tol);
            EXPECT_NEAR(c.yb[II] + c.yb[IJ], 0, tol);
            EXPECT_NEAR(c.yb[JI] + c.yb[JJ], 0, tol);
            EXPECT_NEAR(c.xg[II] + c.xg[IJ], 0, tol);
            EXPECT_NEAR(c.xg[JI] + c.xg[JJ], 0, tol);
            EXPECT_NEAR(c.yg[II] + c.yg[IJ], 0, tol);
            EXPECT_NEAR(c.yg[JI] + c.yg[JJ], 0, tol);
            // rigid rotation of the touching pair
            EXPECT_NEAR(c.ya[IJ] * rho - c.yb[II] - c.yb[JI], 0, tol);
            EXPECT_NEAR(-c.yb[IJ] * rho + c.yc[II] + c.yc[IJ], 0, tol);
            EXPECT_NEAR(-c.yb[JJ] * rho + c.yc[JI] + c.yc[JJ], 0, tol);
            EXPECT_NEAR(c.yg[IJ] * rho + c.yh[II] + c.yh[IJ], 0, tol);
            EXPECT_NEAR(c.yg[JJ] * rho + c.yh[JI] + c.yh[JJ], 0, tol);
            // rigidly moving touching pair in a strain (4.6)
            EXPECT_NEAR(c.xg[II] + c.xg[JI], c.xa[II] * rho, tol);
            EXPECT_NEAR(2 * (c.yg[II] + c.yg[JI]), ai * rf::g_ya(beta) * rho, tol);
            EXPECT_NEAR(2 * (c.yh[II] + c.yh[JI]), c.yb[IJ] * rho, tol);
            EXPECT_NEAR(2 * (c.yh[IJ] + c.yh[JJ]), c.yb[JJ] * rho, tol);  // torque on j (derived)
            EXPECT_NEAR(c.xg[IJ] + c.xg[JJ], -(c.xg[II] + c.xg[JI]), tol);  // F^E_j = -F^E_i
            EXPECT_NEAR(c.yg[IJ] + c.yg[JJ], -(c.yg[II] + c.yg[JI]), tol);
            const double xm = c.xm[II] + c.xm[IJ] + c.xm[JI] + c.xm[JJ];
            const double ym = c.ym[II] + c.ym[IJ] + c.ym[JI] + c.ym[JJ];
            EXPECT_NEAR(1.5 * xm, c.xa[II] * rho * rho, tol);
            EXPECT_NEAR(2 * ym, -c.ya[IJ] * rho * rho, tol);
        }
    }
}

TEST(PairMatrix, AnnihilatesEveryRigidMotionOfTheTouchingPair)
{
    for (double beta : betas) {
        const double ai = 1.1, aj = ai * beta, rho = ai + aj;
        const PairCoefficients c = rf::pair_coefficients(ai, aj);
        for (double h : {0.01, 0.3}) {
            const Vec3 n = random_unit();
            const Mat12 m = pair_matrix(c, n, rf::gap_zeta(h, delta), rf::gap_ell(h, delta));
            const double scale = m.cwiseAbs().maxCoeff();
            for (int k = 0; k < 3; ++k) {
                const Vec3 e = Vec3::Unit(k);
                EXPECT_LT((m * rigid_motion(n, rho, e, Vec3::Zero(), Vec3::Zero())).norm(), 1e-13 * scale);
                // rotation about the centre of i, of j, of the contact point and a random point
                for (const Vec3& x0 : {Vec3(Vec3::Zero()), Vec3(rho * n), Vec3(ai * n), Vec3(random_vector())})
                    EXPECT_LT((m * rigid_motion(n, rho, Vec3::Zero(), e, x0)).norm(), 1e-13 * scale)
                        << "rotation axis " << k << " beta " << beta << " h " << h;
            }
            // relative spin about n
            Vec12 spin = Vec12::Zero();
            spin.segment<3>(3) = n;
            spin.segment<3>(9) = -0.7 * n;
            EXPECT_LT((m * spin).norm(), 1e-13 * scale);
            // a relative translation is resisted
            Vec12 squeeze = Vec12::Zero();
            squeeze.segment<3>(0) = n;
            EXPECT_GT(squeeze.dot(m * squeeze), 0.1);
        }
    }
}

TEST(PairMatrix, IsSymmetricWithSevenZeroEigenvaluesAndTheRestPositive)
{
    for (double beta : betas) {
        const PairCoefficients c = rf::pair_coefficients(1.0, beta);
        for (double h : {0.01, 0.3}) {
            const Vec3 n = random_unit();
            const double zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
            const rf::Block6 rii = rf::pair_block(c, II, n, zeta, ell), rjj = rf::pair_block(c, JJ, n, zeta, ell);
            EXPECT_LT((rii - rii.transpose()).norm(), 1e-14 * rii.norm());
            EXPECT_LT((rjj - rjj.transpose()).norm(), 1e-14 * rjj.norm());
            // the block asked for with ji is the transpose of ij
            EXPECT_LT((rf::pair_block(c, JI, n, zeta, ell) - rf::pair_block(c, IJ, n, zeta, ell).transpose()).norm(),
                      1e-14 * rii.norm());
            const Mat12 m = pair_matrix(c, n, zeta, ell);
            EXPECT_LT((m - m.transpose()).norm(), 1e-14 * m.norm());
            Eigen::SelfAdjointEigenSolver<Mat12> eig(m);
            const auto& ev = eig.eigenvalues();
            const double largest = ev.cwiseAbs().maxCoeff();
            int zeros = 0;
            for (int k = 0; k < 12; ++k) {
                if (std::abs(ev(k)) < 1e-12 * largest)
                    ++zeros;
                else
                    EXPECT_GT(ev(k), 1e-6 * largest) << "eigenvalue " << k << " beta " << beta << " h " << h;
            }
            EXPECT_EQ(zeros, 7) << "beta " << beta << " h " << h << " eigenvalues " << ev.transpose();
        }
    }
}

TEST(PairBlocks, ReproduceTheExplicitForceAndTorqueOfSection4_5)
{
    for (double beta : betas) {
        const double ai = 0.9, aj = ai * beta;
        const PairCoefficients c = rf::pair_coefficients(ai, aj);
        const Vec3 n = random_unit();
        const double zeta = rf::gap_zeta(0.05, delta), ell = rf::gap_ell(0.05, delta);
        const Vec12 v = random_velocities();
        const Mat3 e = random_strain();
        const Vec3 ui = v.segment<3>(0), oi = v.segment<3>(3), uj = v.segment<3>(6), oj = v.segment<3>(9);
        const Mat3 p = n * n.transpose(), q = Mat3::Identity() - p;
        const Vec12 fe = rf::strain_load(c, n, e, zeta, ell);
        const Vec3 fi = -zeta * c.xa[II] * p * (ui - uj) - ell * c.ya[II] * q * (ui - uj) -
                        ell * n.cross(c.yb[II] * oi + c.yb[JI] * oj) + fe.segment<3>(0);
        const Vec3 ti = -ell * (c.yb[II] * ui + c.yb[IJ] * uj).cross(n) - ell * q * (c.yc[II] * oi + c.yc[IJ] * oj) +
                        fe.segment<3>(3);
        // particle j, written the same way from the definitions of A, B, B~, C
        const Vec3 fj = -zeta * p * (c.xa[JI] * ui + c.xa[JJ] * uj) - ell * q * (c.ya[JI] * ui + c.ya[JJ] * uj) -
                        ell * n.cross(c.yb[IJ] * oi + c.yb[JJ] * oj) + fe.segment<3>(6);
        const Vec3 tj = -ell * (c.yb[JI] * ui + c.yb[JJ] * uj).cross(n) - ell * q * (c.yc[JI] * oi + c.yc[JJ] * oj) +
                        fe.segment<3>(9);
        const Vec12 loads = pair_loads(c, n, zeta, ell, v, e);
        const double tol = 1e-12 * zeta;
        EXPECT_LT((loads.segment<3>(0) - fi).norm(), tol);
        EXPECT_LT((loads.segment<3>(3) - ti).norm(), tol);
        EXPECT_LT((loads.segment<3>(6) - fj).norm(), tol);
        EXPECT_LT((loads.segment<3>(9) - tj).norm(), tol);
    }
}

// Independent transcription of 4.6 and 4.7 per particle.
Vec12 strain_load_by_hand(const PairCoefficients& c, const Vec3& n, const Mat3& e, double zeta, double ell)
{
    const Vec3 en = e * n;
    const double nen = n.dot(en);
    Vec12 f;
    const int alpha[2][2] = {{II, JI}, {IJ, JJ}};  // (i alpha, j alpha) for alpha = i, j
    for (int a = 0; a < 2; ++a) {
        const int ia = alpha[a][0], ja = alpha[a][1];
        f.segment<3>(6 * a) = zeta * (c.xg[ia] + c.xg[ja]) * nen * n + 2 * ell * (c.yg[ia] + c.yg[ja]) * (en - nen * n);
        f.segment<3>(6 * a + 3) = 2 * ell * (c.yh[ia] + c.yh[ja]) * n.cross(en);
    }
    return f;
}

Mat3 symm(const Vec3& a, const Vec3& b) { return 0.5 * (a * b.transpose() + b * a.transpose()); }

std::array<Mat3, 2> stresslets_by_hand(const PairCoefficients& c, const Vec3& n, const Mat3& e, double zeta,
                                       double ell, const Vec12& v)
{
    const Mat3 p = n * n.transpose();
    const Vec3 en = e * n;
    const double nen = n.dot(en);
    const int index[2][2] = {{II, IJ}, {JI, JJ}};  // alpha beta
    std::array<Mat3, 2> s;
    for (int a = 0; a < 2; ++a) {
        s[a].setZero();
        for (int b = 0; b < 2; ++b) {
            const int ab = index[a][b];
            const Vec3 du = v.segment<3>(6 * b), dom = v.segment<3>(6 * b + 3);
            s[a] += -zeta * c.xg[ab] * n.dot(du) * p - 2 * ell * c.yg[ab] * (symm(n, du) - n.dot(du) * p) -
                    2 * ell * c.yh[ab] * symm(n, dom.cross(n));
        }
        const int ai_ = index[a][0], aj_ = index[a][1];
        s[a] += 1.5 * zeta * (c.xm[ai_] + c.xm[aj_]) * nen * p + 2 * ell * (c.ym[ai_] + c.ym[aj_]) * (symm(n, en) - nen * p);
    }
    return s;
}

TEST(StrainLoadAndStresslet, AgreeWithAnIndependentTranscriptionOfSections4_6And4_7)
{
    for (double beta : betas) {
        const PairCoefficients c = rf::pair_coefficients(1.2, 1.2 * beta);
        const Vec3 n = random_unit();
        const double zeta = rf::gap_zeta(0.02, delta), ell = rf::gap_ell(0.02, delta);
        const Mat3 e = random_strain();
        const Vec12 v = random_velocities();
        EXPECT_LT((rf::strain_load(c, n, e, zeta, ell) - strain_load_by_hand(c, n, e, zeta, ell)).norm(), 1e-12 * zeta);
        const auto s = stresslets_by_hand(c, n, e, zeta, ell, v);
        EXPECT_LT((pair_stresslet(c, n, zeta, ell, v, e) - (s[0] + s[1])).norm(), 1e-12 * zeta);
        // E:M:E equals the strain stresslet contracted with E
        EXPECT_NEAR(rf::strain_dissipation(c, n, e, zeta, ell), contract(rf::stresslet_strain(c, n, e, zeta, ell), e),
                    1e-12 * zeta);
        // the X part of the pair stresslet is the force dipole (ai + aj) n F^sq_i
        const PairCoefficients c1 = rf::pair_coefficients(1.2, 1.2 * beta);
        const double rho = 1.2 * (1 + beta);
        const Vec3 du = v.segment<3>(0) - v.segment<3>(6);
        const Vec3 fsq = zeta * c1.xa[II] * (rho * n.dot(e * n) - n.dot(du)) * n;
        const Mat3 x_part = rf::stresslet_velocity(c1, n, zeta, 0.0, v.segment<3>(0), v.segment<3>(3), v.segment<3>(6),
                                                   v.segment<3>(9)) +
                            rf::stresslet_strain(c1, n, e, zeta, 0.0);
        EXPECT_LT((x_part - rho * n * fsq.transpose()).norm(), 1e-12 * zeta);
    }
}

TEST(StrainLoad, IsEqualAndOppositeOnTheTwoSpheres)
{
    for (double beta : betas) {
        const PairCoefficients c = rf::pair_coefficients(1.0, beta);
        const Vec3 n = random_unit();
        const Vec12 f = rf::strain_load(c, n, random_strain(), 7.0, 3.0);
        EXPECT_LT((f.segment<3>(0) + f.segment<3>(6)).norm(), 1e-13);
    }
}

TEST(PairLoadsAndStresslet, VanishForARigidlyMovingTouchingPairInAStrain)
{
    // i at 0, j at rho n, pure strain E (no vorticity): the pair moving rigidly has
    // non-affine velocity of j relative to i equal to -rho E.n, plus any rigid motion.
    for (double beta : betas) {
        const double ai = 1.0, aj = beta, rho = ai + aj;
        const PairCoefficients c = rf::pair_coefficients(ai, aj);
        for (double h : {0.01, 0.3}) {
            const double zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
            const Vec3 n = random_unit();
            const Mat3 e = random_strain();
            Vec12 v = rigid_motion(n, rho, random_vector(), random_vector(), random_vector());
            v.segment<3>(6) -= rho * e * n;
            const Vec12 loads = pair_loads(c, n, zeta, ell, v, e);
            EXPECT_LT(loads.norm(), 1e-12 * zeta) << "beta " << beta << " h " << h << " loads " << loads.transpose();
            EXPECT_LT(pair_stresslet(c, n, zeta, ell, v, e).norm(), 1e-12 * zeta) << "beta " << beta << " h " << h;
        }
    }
}

// ---------------------------------------------------------------- grand resistance

TEST(Stresslet, VelocityTermsAreTheTransposeOfTheStrainLoad)
{
    // S^(U,Omega) : E = -(dU_i.F^E_i + dO_i.T^E_i + dU_j.F^E_j + dO_j.T^E_j)
    for (double beta : betas) {
        const PairCoefficients c = rf::pair_coefficients(1.0, beta);
        for (int trial = 0; trial < 5; ++trial) {
            const Vec3 n = random_unit();
            const double h = uniform(0.001, 0.5);
            const double zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
            const Vec12 v = random_velocities();
            const Mat3 e = random_strain();
            const Mat3 su = rf::stresslet_velocity(c, n, zeta, ell, v.segment<3>(0), v.segment<3>(3), v.segment<3>(6),
                                                   v.segment<3>(9));
            EXPECT_NEAR(contract(su, e), -v.dot(rf::strain_load(c, n, e, zeta, ell)), 1e-12 * zeta)
                << "beta " << beta;
        }
    }
}

// 17x17 grand resistance on (dU_i, dO_i, dU_j, dO_j, e_1..e_5) with E = sum e_k B_k:
// [[R, -F], [S, M]] where F(:, k) = strain_load(B_k), S(k, :) = stresslet_velocity(unit) : B_k,
// M(k, l) = stresslet_strain(B_l) : B_k.
struct Grand {
    Mat17 matrix;
    Eigen::Matrix<double, 12, 5> f;
    Eigen::Matrix<double, 5, 12> s;
};

Grand grand_resistance(const PairCoefficients& c, const Vec3& n, double zeta, double ell)
{
    const auto basis = strain_basis();
    Grand g;
    g.matrix.setZero();
    g.matrix.topLeftCorner<12, 12>() = pair_matrix(c, n, zeta, ell);
    for (int k = 0; k < 5; ++k) g.f.col(k) = rf::strain_load(c, n, basis[k], zeta, ell);
    for (int m = 0; m < 12; ++m) {
        Vec12 unit = Vec12::Unit(m);
        const Mat3 su = rf::stresslet_velocity(c, n, zeta, ell, unit.segment<3>(0), unit.segment<3>(3),
                                               unit.segment<3>(6), unit.segment<3>(9));
        for (int k = 0; k < 5; ++k) g.s(k, m) = contract(su, basis[k]);
    }
    g.matrix.topRightCorner<12, 5>() = -g.f;
    g.matrix.bottomLeftCorner<5, 12>() = g.s;
    for (int k = 0; k < 5; ++k)
        for (int l = 0; l < 5; ++l)
            g.matrix(12 + k, 12 + l) = contract(rf::stresslet_strain(c, n, basis[l], zeta, ell), basis[k]);
    return g;
}

TEST(GrandResistance, IsSymmetricAndPositiveSemiDefinite)
{
    for (double beta : betas) {
        const PairCoefficients c = rf::pair_coefficients(1.0, beta);
        for (double h : {0.01, 0.3}) {
            const Vec3 n = random_unit();
            const Grand g = grand_resistance(c, n, rf::gap_zeta(h, delta), rf::gap_ell(h, delta));
            const double scale = g.matrix.cwiseAbs().maxCoeff();
            EXPECT_LT((g.s + g.f.transpose()).norm(), 1e-13 * scale) << "beta " << beta << " h " << h;
            EXPECT_LT((g.matrix - g.matrix.transpose()).norm(), 1e-13 * scale) << "beta " << beta << " h " << h;
            const Mat17 symmetric = 0.5 * (g.matrix + g.matrix.transpose());
            Eigen::SelfAdjointEigenSolver<Mat17> eig(symmetric);
            const auto& ev = eig.eigenvalues();
            EXPECT_GT(ev.minCoeff(), -1e-12 * scale) << "beta " << beta << " h " << h << " eigenvalues "
                                                     << ev.transpose();
            // null space: 7 rigid/spin motions of the pair matrix plus one rigid motion per strain
            int zeros = 0;
            for (int k = 0; k < 17; ++k) zeros += std::abs(ev(k)) < 1e-12 * scale;
            EXPECT_EQ(zeros, 12) << "beta " << beta << " h " << h << " eigenvalues " << ev.transpose();
        }
    }
}

// ---------------------------------------------------------------- squeeze and shear modes

TEST(PairBlocks, GiveTheReynoldsSqueezeForceWithTheReducedRadius)
{
    // F_i = -6 pi eta0 a*^2 V/(g + delta abar) n, V = (U_i - U_j).n, g = abar h.
    for (const auto& radii : std::vector<std::array<double, 2>>{{1.0, 1.0}, {1.0, 1.4}, {1.2, 1.0}, {1.4, 1.2}}) {
        const double ai = radii[0], aj = radii[1];
        const PairCoefficients c = rf::pair_coefficients(ai, aj);
        const double astar = ai * aj / (ai + aj), abar = (ai + aj) / 2;
        for (double h : {0.001, 0.01, 0.2}) {
            const Vec3 n = random_unit();
            const double g = abar * h, approach = 0.37;
            const Vec3 common = random_vector();
            Vec12 v = Vec12::Zero();
            v.segment<3>(0) = common + 0.25 * n;
            v.segment<3>(6) = common + (0.25 - approach) * n;
            const double zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
            const Vec12 loads = -pair_matrix(c, n, zeta, ell) * v;
            const Vec3 expected = -astar * astar * approach / (g + delta * abar) * n;
            EXPECT_LT((loads.segment<3>(0) - expected).norm(), 1e-12 * expected.norm())
                << "radii " << ai << ", " << aj << " h " << h;
            EXPECT_LT((loads.segment<3>(6) + expected).norm(), 1e-12 * expected.norm());
            if (ai == aj) {
                EXPECT_NEAR(loads.segment<3>(0).dot(n), -approach / (4 * (g + delta)), 1e-12);
            }
        }
    }
}

TEST(PairBlocks, GiveTheShearModeForceOfEqualSpheres)
{
    // F_i = -pi eta0 a ln(1/(h+delta)) V_t = -(1/6) ln(1/(h+delta)) V_t.
    const PairCoefficients c = rf::pair_coefficients(1.0, 1.0);
    for (double h : {0.001, 0.01, 0.2}) {
        const Vec3 n = random_unit();
        const Mat3 q = Mat3::Identity() - n * n.transpose();
        const Vec3 common = random_vector();
        const Vec3 vt = q * random_vector();
        Vec12 v = Vec12::Zero();
        v.segment<3>(0) = common + vt;
        v.segment<3>(6) = common;
        const Vec12 loads = -pair_matrix(c, n, rf::gap_zeta(h, delta), rf::gap_ell(h, delta)) * v;
        const Vec3 expected = -std::log(1 / (h + delta)) / 6 * vt;
        EXPECT_LT((loads.segment<3>(0) - expected).norm(), 1e-13) << "h " << h;
        EXPECT_LT((loads.segment<3>(6) + expected).norm(), 1e-13) << "h " << h;
    }
}

// ---------------------------------------------------------------- two spheres on the extension axis (13.7)

TEST(TwoEqualSpheres, OnTheExtensionAxisHaveTheKnownVelocitiesAndStresslet)
{
    const double h = 0.01, eps_dot = 0.5;
    const PairCoefficients c = rf::pair_coefficients(1.0, 1.0);
    const Vec3 n = Vec3::UnitX();
    const double zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
    Mat3 e = Mat3::Zero();
    e(0, 0) = eps_dot;
    e(1, 1) = -eps_dot;
    Mat12 r = pair_matrix(c, n, zeta, ell);
    for (int p = 0; p < 2; ++p) {
        for (int k = 0; k < 3; ++k) r(6 * p + k, 6 * p + k) += 1.0;        // drag a_i
        for (int k = 3; k < 6; ++k) r(6 * p + k, 6 * p + k) += 4.0 / 3.0;  // 4/3 a_i^3
    }
    const Vec12 v = r.ldlt().solve(rf::strain_load(c, n, e, zeta, ell));
    const double x = 1 / (4 * (h + delta));
    const double du = 2 * x * eps_dot / (1 + 2 * x);
    EXPECT_NEAR(du, 0.4892367906, 1e-10);
    Vec12 expected = Vec12::Zero();
    expected(0) = du;
    expected(6) = -du;
    EXPECT_LT((v - expected).cwiseAbs().maxCoeff(), 1e-9) << v.transpose();
    const Mat3 s = pair_stresslet(c, n, zeta, ell, v, e);
    Mat3 s_expected = Mat3::Zero();
    s_expected(0, 0) = 4 * x * eps_dot / (1 + 2 * x);
    EXPECT_NEAR(s_expected(0, 0), 0.9784735812, 1e-10);
    EXPECT_LT((s - s_expected).cwiseAbs().maxCoeff(), 1e-9) << s;
}

// ---------------------------------------------------------------- label and frame invariance (13.13)

TEST(PairFormulas, AreInvariantUnderSwappingTheLabels)
{
    for (int trial = 0; trial < 10; ++trial) {
        const double ai = uniform(0.8, 1.6), aj = uniform(0.8, 1.6);
        const PairCoefficients c = rf::pair_coefficients(ai, aj), cs = rf::pair_coefficients(aj, ai);
        const Vec3 n = random_unit();
        const double h = uniform(0.001, 0.5), zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
        const Mat3 e = random_strain();
        const Vec12 v = random_velocities();
        Vec12 vs;
        vs << v.segment<6>(6), v.segment<6>(0);
        const Vec12 loads = pair_loads(c, n, zeta, ell, v, e);
        const Vec12 loads_s = pair_loads(cs, -n, zeta, ell, vs, e);
        const double tol = 1e-12 * zeta;
        EXPECT_LT((loads.segment<6>(0) - loads_s.segment<6>(6)).norm(), tol) << "trial " << trial;
        EXPECT_LT((loads.segment<6>(6) - loads_s.segment<6>(0)).norm(), tol) << "trial " << trial;
        const Vec12 fe = rf::strain_load(c, n, e, zeta, ell), fe_s = rf::strain_load(cs, -n, e, zeta, ell);
        EXPECT_LT((fe.segment<6>(0) - fe_s.segment<6>(6)).norm(), tol);
        EXPECT_LT((fe.segment<6>(6) - fe_s.segment<6>(0)).norm(), tol);
        EXPECT_LT((pair_stresslet(c, n, zeta, ell, v, e) - pair_stresslet(cs, -n, zeta, ell, vs, e)).norm(), tol);
        // per-particle stresslets are exchanged as well
        const auto s = stresslets_by_hand(c, n, e, zeta, ell, v), ss = stresslets_by_hand(cs, -n, e, zeta, ell, vs);
        EXPECT_LT((s[0] - ss[1]).norm(), tol);
        EXPECT_LT((s[1] - ss[0]).norm(), tol);
        EXPECT_NEAR(rf::strain_dissipation(c, n, e, zeta, ell), rf::strain_dissipation(cs, -n, e, zeta, ell), tol);
        // the 12x12 matrices are related by the permutation of the particles
        const Mat12 m = pair_matrix(c, n, zeta, ell), ms = pair_matrix(cs, -n, zeta, ell);
        Mat12 perm = Mat12::Zero();
        perm.topRightCorner<6, 6>().setIdentity();
        perm.bottomLeftCorner<6, 6>().setIdentity();
        EXPECT_LT((perm * m * perm.transpose() - ms).norm(), tol);
    }
}

TEST(PairFormulas, RotateWithTheConfiguration)
{
    for (int trial = 0; trial < 10; ++trial) {
        const double ai = uniform(0.8, 1.6), aj = uniform(0.8, 1.6);
        const PairCoefficients c = rf::pair_coefficients(ai, aj);
        const Vec3 n = random_unit();
        const double h = uniform(0.001, 0.5), zeta = rf::gap_zeta(h, delta), ell = rf::gap_ell(h, delta);
        const Mat3 e = random_strain();
        const Vec12 v = random_velocities();
        const Mat3 q = random_rotation();
        ASSERT_NEAR(q.determinant(), 1.0, 1e-12);
        Vec12 vr;
        for (int k = 0; k < 4; ++k) vr.segment<3>(3 * k) = q * v.segment<3>(3 * k);
        const Mat3 er = q * e * q.transpose();
        const Vec3 nr = q * n;
        const Vec12 loads = pair_loads(c, n, zeta, ell, v, e), loads_r = pair_loads(c, nr, zeta, ell, vr, er);
        const double tol = 1e-12 * zeta;
        for (int k = 0; k < 4; ++k)
            EXPECT_LT((q * loads.segment<3>(3 * k) - loads_r.segment<3>(3 * k)).norm(), tol) << "trial " << trial;
        const Mat3 s = pair_stresslet(c, n, zeta, ell, v, e), sr = pair_stresslet(c, nr, zeta, ell, vr, er);
        EXPECT_LT((q * s * q.transpose() - sr).norm(), tol) << "trial " << trial;
        EXPECT_NEAR(rf::strain_dissipation(c, n, e, zeta, ell), rf::strain_dissipation(c, nr, er, zeta, ell), tol);
    }
}

// The remembered families are bitwise those computed, for one and two sizes (hits) and for more
// pairs of radii than it remembers (every lookup a miss, the oldest entry replaced), interleaved.
TEST(ResistanceFunctions, RememberedPairCoefficientsAreBitwiseTheComputedOnes)
{
    const auto same = [](const PairCoefficients& a, const PairCoefficients& b) {
        return std::memcmp(&a, &b, sizeof a) == 0;
    };
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> radius(0.5, 4.0);
    std::vector<std::pair<double, double>> pairs = {{1, 1}, {1, 1.4}, {1.4, 1}, {1.4, 1.4}};
    for (int k = 0; k < 12; ++k) pairs.emplace_back(radius(rng), radius(rng));
    for (int round = 0; round < 3; ++round)
        for (std::size_t k = 0; k < pairs.size(); ++k) {
            const auto& [ai, aj] = pairs[(k * 7 + round) % pairs.size()];
            EXPECT_TRUE(same(rf::pair_coefficients(ai, aj), rf::compute_pair_coefficients(ai, aj))) << ai << " " << aj;
            EXPECT_TRUE(same(rf::pair_coefficients(1, 1), rf::compute_pair_coefficients(1, 1)));
        }
}

}  // namespace
