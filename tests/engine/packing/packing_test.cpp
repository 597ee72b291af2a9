// packing_test.cpp: the random packing generator (packing/packing.*, physics.md 12): species
// numbers and boxes of physics.md's examples, overlap-free packings at phi = 0.60 checked by
// an independent all-pairs loop, determinism (seeds, thread counts), thin-box refusal.
#include "engine/packing/packing.hpp"

#include "engine/model/error.hpp"
#include "tests/support/brute_force_overlap.hpp"

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <unistd.h>

namespace {

io::GeneratorSpec spec(int n, double phi, double beta, std::uint64_t seed = 1,
                           std::array<double, 3> aspect = {5, 5, 1})
{
    io::GeneratorSpec s;
    s.aspect = aspect;
    s.n = n;
    s.phi = phi;
    s.size_ratio = beta;
    s.seed = seed;
    return s;
}

double volume_fraction(const io::Configuration& c)
{
    return 4.0 / 3.0 * std::numbers::pi * c.radius.array().cube().sum() / (c.lx * c.ly * c.lz);
}

bool bitwise_equal(const io::Configuration& a, const io::Configuration& b)
{
    return a.lx == b.lx && a.ly == b.ly && a.lz == b.lz && a.position == b.position &&
           a.radius == b.radius;
}

void expect_valid_packing(const io::Configuration& c, const io::GeneratorSpec& s)
{
    ASSERT_EQ(c.size(), static_cast<std::size_t>(s.n));
    const auto counts = packing::species_counts(s);
    EXPECT_EQ((c.radius.array() == 1.0).count(), counts.small);
    EXPECT_EQ((c.radius.array() == s.size_ratio).count(), s.size_ratio == 1 ? s.n : counts.large);
    EXPECT_NEAR(volume_fraction(c), s.phi, 1e-12);
    const double overlap = test_support::brute_force_max_overlap(c, -1e300);
    EXPECT_LT(overlap, 0.0) << "every pair has a surface gap (the radii were inflated while relaxing)";
    EXPECT_NEAR(io::max_surface_overlap(c), overlap, 1e-12);  // the cell list agrees
    const double box[3] = {c.lx, c.ly, c.lz};
    for (Eigen::Index i = 0; i < c.position.cols(); ++i)
        for (int d = 0; d < 3; ++d) {
            ASSERT_GE(c.position(d, i), 0.0);
            ASSERT_LT(c.position(d, i), box[d]);
        }
}

TEST(Packing, SpeciesNumbersFollowTheVolumeFractions)
{
    EXPECT_EQ(packing::species_counts(spec(2000, 0.54, 1.2)).small, 1267);
    EXPECT_EQ(packing::species_counts(spec(2000, 0.54, 1.2)).large, 733);
    EXPECT_EQ(packing::species_counts(spec(2000, 0.54, 1.4)).small, 1466);
    EXPECT_EQ(packing::species_counts(spec(2000, 0.54, 1.4)).large, 534);
    EXPECT_EQ(packing::species_counts(spec(2000, 0.54, 1.0)).small, 2000);
    EXPECT_EQ(packing::species_counts(spec(2000, 0.54, 1.0)).large, 0);

    // phi2/phi = 0.25 at beta = 1.4: N1/N2 = 2.744 * 3.
    auto s = spec(1000, 0.54, 1.4);
    s.large_volume_fraction = 0.25;
    EXPECT_EQ(packing::species_counts(s).small, static_cast<int>(std::lround(1000 * 8.232 / 9.232)));
    s.large_volume_fraction = 0.0;
    EXPECT_EQ(packing::species_counts(s).small, 1000);
    s.large_volume_fraction = 1.0;
    EXPECT_THROW(packing::species_counts(s), model::Error);
}

TEST(Packing, BoxesMatchThePhysicsExamples)
{
    auto box = packing::packing_box(spec(2000, 0.50, 1.0));
    EXPECT_NEAR(box[2], 8.7512, 5e-5);
    EXPECT_NEAR(box[0], 43.7562, 5e-5);
    EXPECT_EQ(box[0], box[1]);
    box = packing::packing_box(spec(2000, 0.54, 1.0));
    EXPECT_NEAR(box[2], 8.5296, 5e-5);
    EXPECT_NEAR(box[0], 42.6480, 5e-5);
    box = packing::packing_box(spec(2000, 0.56, 1.0));
    EXPECT_NEAR(box[2], 8.4268, 5e-5);
    EXPECT_NEAR(box[0], 42.1341, 5e-5);
    box = packing::packing_box(spec(2000, 0.54, 1.4));
    EXPECT_NEAR(box[2], 9.6888, 5e-5);
    EXPECT_NEAR(box[0], 5 * box[2], 1e-12);

    auto s = spec(500, 0.54, 1.0);
    s.aspect = {2, 3, 4};
    box = packing::packing_box(s);
    EXPECT_NEAR(box[1] / box[0], 1.5, 1e-14);
    EXPECT_NEAR(box[2] / box[0], 2.0, 1e-14);
    EXPECT_NEAR(box[0] * box[1] * box[2], 500 * 4.0 / 3.0 * std::numbers::pi / 0.54, 1e-9);
}

TEST(Packing, MonodisperseReachesPhi060WithoutOverlaps)
{
    const auto s = spec(500, 0.60, 1.0, 3, {5, 5, 2});
    const auto c = packing::generate_packing(s, 2.9);
    expect_valid_packing(c, s);
}

TEST(Packing, BidisperseReachesPhi060WithoutOverlaps)
{
    const auto s = spec(500, 0.60, 1.4, 4, {5, 5, 2});
    const auto c = packing::generate_packing(s, 3.9);
    expect_valid_packing(c, s);
    EXPECT_EQ(packing::species_counts(s).small, 366);
    // Species are assigned by index: the first N1 small, the rest large.
    EXPECT_EQ(c.radius(365), 1.0);
    EXPECT_EQ(c.radius(366), 1.4);
}

TEST(Packing, Phi054AtN2000IsOverlapFree)
{
    const auto s = spec(2000, 0.54, 1.4, 5);
    const auto c = packing::generate_packing(s, 3.9);
    expect_valid_packing(c, s);
    EXPECT_NEAR(c.lz, 9.6888, 5e-5);
}

TEST(Packing, CommentsRecordTheParameters)
{
    auto s = spec(200, 0.5, 1.4, 42);
    s.aspect = {3, 3, 2};
    const auto c = packing::generate_packing(s, 0);
    std::string all;
    for (const auto& line : c.comments) all += line + "\n";
    for (const char* part : {"generator version 2", "N = 200", "N1 = 147", "N2 = 53",
                             "phi = 0.5", "size ratio = 1.4", "aspect = 3:3:2", "seed = 42",
                             "max surface overlap = -"})
        EXPECT_NE(all.find(part), std::string::npos) << part << " missing from\n" << all;
}

TEST(Packing, SameSeedGivesTheSamePackingAndSeedsDiffer)
{
    const auto a = packing::generate_packing(spec(300, 0.58, 1.4, 11, {5, 5, 2}), 0);
    const auto b = packing::generate_packing(spec(300, 0.58, 1.4, 11, {5, 5, 2}), 0);
    const auto c = packing::generate_packing(spec(300, 0.58, 1.4, 12, {5, 5, 2}), 0);
    EXPECT_TRUE(bitwise_equal(a, b));
    EXPECT_EQ(a.comments, b.comments);
    EXPECT_FALSE(bitwise_equal(a, c));
    EXPECT_EQ(a.lx, c.lx);  // the box depends only on N, phi, the species and the aspect
}

TEST(Packing, EachSpeciesIsListedByAscendingY)
{
    // Near in the list, near in space along the axis neither flow mixes fast; the small
    // particles still come first.
    const auto s = spec(400, 0.55, 1.4, 3, {5, 5, 2});
    const auto c = packing::generate_packing(s, 0);
    const auto n1 = static_cast<Eigen::Index>(packing::species_counts(s).small);
    for (Eigen::Index i = 1; i < c.radius.size(); ++i)
        if (i != n1) EXPECT_LE(c.position(1, i - 1), c.position(1, i)) << "particle " << i;
    EXPECT_EQ(c.radius(n1 - 1), 1.0);
    EXPECT_EQ(c.radius(n1), 1.4);
}

TEST(Packing, OneAndTwoThreadsGiveBitwiseTheSamePacking)
{
    const auto s = spec(1000, 0.60, 1.4, 9);
    io::Configuration one, two;
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        one = packing::generate_packing(s, 0);
    }
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        two = packing::generate_packing(s, 0);
    }
    EXPECT_TRUE(bitwise_equal(one, two));
}

TEST(Packing, ThinBoxIsRefusedWithAnAspectThatWorks)
{
    const auto s = spec(50, 0.54, 1.0);
    try {
        (void)packing::generate_packing(s, 2.9);
        FAIL() << "a 2.5 a thin box was accepted";
    } catch (const model::Error& e) {
        const std::string msg = e.what();
        EXPECT_EQ(msg.rfind("box 12.5 x 12.5 x 2.49 a (N = 50, phi = 0.54, aspect 5:5:1) is "
                            "thinner than twice the interaction range 2.9 a; use a thicker "
                            "aspect such as particles.generator.aspect = [5, 5, 4]", 0), 0u)
            << msg;
    }

    // The suggestion does work.
    auto thicker = s;
    thicker.aspect = {5, 5, 4};
    const auto c = packing::generate_packing(thicker, 2.9);
    EXPECT_GE(std::min({c.lx, c.ly, c.lz}), 5.8);

    // When even a cube is too small, the message asks for more particles.
    try {
        (void)packing::generate_packing(spec(10, 0.54, 1.0), 2.9);
        FAIL() << "a box smaller than the range in every direction was accepted";
    } catch (const model::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no aspect helps"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("use more particles, N >= "), std::string::npos);
    }
}

TEST(Packing, InvalidSpecsAndJammedTargetsAreRefused)
{
    EXPECT_THROW(packing::generate_packing(spec(1, 0.5, 1.0), 0), model::Error);
    EXPECT_THROW(packing::generate_packing(spec(100, 0.8, 1.0), 0), model::Error);
    EXPECT_THROW(packing::generate_packing(spec(100, 0.5, 0.7), 0), model::Error);
    EXPECT_THROW(packing::generate_packing(spec(100, 0.5, 1.0), -1), model::Error);
    auto flat = spec(100, 0.5, 1.0);
    flat.aspect = {1, 0, 1};
    EXPECT_THROW(packing::generate_packing(flat, 0), model::Error);

    // Beyond random close packing the relaxation stalls and says so.
    auto jammed = spec(100, 0.68, 1.0);
    jammed.aspect = {1, 1, 1};
    try {
        (void)packing::generate_packing(jammed, 0);
        FAIL() << "phi = 0.68 accepted";
    } catch (const model::Error& e) {
        EXPECT_NE(std::string(e.what()).find("no overlap-free packing of N = 100 at phi = 0.68"),
                  std::string::npos)
            << e.what();
    }
}

TEST(Packing, ReadsBackThroughTheConfigurationFile)
{
    const auto s = spec(500, 0.60, 1.4, 21, {5, 5, 2});
    const auto c = packing::generate_packing(s, 3.9);
    const auto path = std::filesystem::temp_directory_path() /
                      ("suspflow_packing_test_" + std::to_string(::getpid()) + ".txt");
    io::write_configuration(path.string(), c);
    const auto back = io::read_configuration(path.string(), 1e-3);
    std::filesystem::remove(path);
    EXPECT_TRUE(bitwise_equal(c, back));
    EXPECT_EQ(c.comments, back.comments);
}

}  // namespace

// A generated box too thin for its N takes the thinnest aspect with the same long edges that fits
// (the third entry raised) and says so in one note; a box that fits, or one no aspect can save,
// is left as it is (check_generator refuses the second, naming the N that would do).
TEST(Packing, AThinBoxIsThickenedWithANote)
{
    auto s = spec(150, 0.5, 1.4, 1, {5, 5, 1});
    const double range = (2.0 + 0.5) * 1.4 + 0.2;
    const auto note = packing::thicken_thin_box(s, range);
    ASSERT_TRUE(note.has_value());
    EXPECT_NE(note->find("is thinner than twice the interaction range 3.7 a; using aspect 5:5:3 instead"), std::string::npos)
        << *note;
    EXPECT_EQ(s.aspect, (std::array<double, 3>{5, 5, 3}));
    const auto edges = packing::packing_box(s);
    EXPECT_GE(*std::min_element(edges.begin(), edges.end()), 2 * range);
    EXPECT_NO_THROW(packing::check_generator(s, range));
    auto raised_once = s;
    EXPECT_FALSE(packing::thicken_thin_box(raised_once, range).has_value()) << "a box that fits keeps its aspect";
    auto hopeless = spec(2, 0.54, 1.0, 1, {5, 5, 2});
    EXPECT_FALSE(packing::thicken_thin_box(hopeless, 2.7).has_value());
    EXPECT_EQ(hopeless.aspect, (std::array<double, 3>{5, 5, 2}));
    EXPECT_THROW(packing::check_generator(hopeless, 2.7), model::Error);
}
