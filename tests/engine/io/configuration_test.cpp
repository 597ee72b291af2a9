// configuration_test.cpp: the plain-text configuration format (io/configuration.*):
// reference files, bitwise write/read round trips, atomic writes, and one test per rejection
// (each message names the file, the line, the value and what was expected).
#include "engine/io/configuration.hpp"

#include "engine/model/error.hpp"
#include "tests/support/brute_force_overlap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

const std::string reference_dir = SUSPFLOW_REFERENCE_DIR;

// A fresh directory per test, removed afterwards.
class ConfigurationFiles : public ::testing::Test {
protected:
    void SetUp() override
    {
        static std::atomic<int> counter{0};
        dir_ = fs::temp_directory_path() /
               ("suspflow_configuration_test_" + std::to_string(::getpid()) + "_" +
                std::to_string(counter++));
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string file(const std::string& name, const std::string& text)
    {
        const std::string path = (dir_ / name).string();
        std::ofstream(path, std::ios::binary) << text;
        return path;
    }

    // The message of the model::Error that reading `path` throws ("" when it does not throw).
    static std::string error_of(const std::string& path, double max_overlap = 0.1)
    {
        try {
            read_configuration_for_test(path, max_overlap);
        } catch (const model::Error& e) {
            return e.what();
        }
        return "";
    }
    static void read_configuration_for_test(const std::string& path, double max_overlap)
    {
        (void)io::read_configuration(path, max_overlap);
    }

    fs::path dir_;
};

// Header and two well separated particles in a 10 x 10 x 10 box, for error tests to extend.
const std::string box10 = "# test\n10 10 10\n1 1 1 1\n5 5 5 1\n";

void expect_same(const io::Configuration& a, const io::Configuration& b)
{
    EXPECT_EQ(a.lx, b.lx);
    EXPECT_EQ(a.ly, b.ly);
    EXPECT_EQ(a.lz, b.lz);
    ASSERT_EQ(a.size(), b.size());
    for (Eigen::Index i = 0; i < a.position.cols(); ++i) {
        for (int d = 0; d < 3; ++d) ASSERT_EQ(a.position(d, i), b.position(d, i)) << i;
        ASSERT_EQ(a.radius(i), b.radius(i)) << i;
    }
    EXPECT_EQ(a.comments, b.comments);
}

TEST(Configuration, ReadsTheContactFreeReference)
{
    const auto c = io::read_configuration(reference_dir + "/conf_N500_phi054.txt");
    ASSERT_EQ(c.size(), 500u);
    EXPECT_DOUBLE_EQ(c.lx, 21.3239810297501);
    EXPECT_DOUBLE_EQ(c.lz, 8.52959241190006);
    EXPECT_EQ(c.comments.size(), 4u);
    EXPECT_EQ(c.comments[0].rfind("N=500 monodisperse", 0), 0u);
    // The header records a minimum reduced gap of 0.010075 (radius 1: surface gap = h).
    EXPECT_NEAR(io::max_surface_overlap(c), -0.010075, 1e-6);
    EXPECT_EQ(c.radius.minCoeff(), 1.0);
}

TEST(Configuration, ReadsTheReferenceWithContactsAndRejectsItBelowItsOverlap)
{
    const std::string path = reference_dir + "/conf_N500_contacts.txt";
    const auto c = io::read_configuration(path, 0.1);
    ASSERT_EQ(c.size(), 500u);
    // Header: min reduced gap -0.008016, i.e. a deepest overlap of 0.008016 a.
    EXPECT_NEAR(io::max_surface_overlap(c), 0.008016, 1e-6);

    try {
        (void)io::read_configuration(path, 0.005);
        FAIL() << "overlaps of 0.008 a accepted with max_overlap 0.005";
    } catch (const model::Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path + ": particles "), std::string::npos) << msg;
        EXPECT_NE(msg.find("overlap by 0.0080"), std::string::npos) << msg;
        EXPECT_NE(msg.find("max_overlap = 0.005"), std::string::npos) << msg;
    }
}

// The cell-list search against all pairs, in boxes with fewer than three cells along z.
TEST(Configuration, MaxSurfaceOverlapMatchesAllPairs)
{
    auto all_pairs = [](const io::Configuration& c) {
        return test_support::brute_force_max_overlap(c, -1);
    };
    for (const char* name : {"/conf_N500_phi054.txt", "/conf_N500_contacts.txt"}) {
        const auto c = io::read_configuration(reference_dir + name);
        EXPECT_EQ(io::max_surface_overlap(c), all_pairs(c)) << name;
    }

    // Overlap across the z faces of a box only one cell thick.
    io::Configuration thin;
    thin.lx = 30;
    thin.ly = 30;
    thin.lz = 2.5;
    thin.position.resize(3, 3);
    thin.position.col(0) << 1, 1, 0.1;
    thin.position.col(1) << 1.5, 1, 2.3;
    thin.position.col(2) << 20, 20, 1;
    thin.radius = Eigen::VectorXd::Ones(3);
    EXPECT_NEAR(io::max_surface_overlap(thin), all_pairs(thin), 1e-15);
    EXPECT_NEAR(io::max_surface_overlap(thin), 2 - std::sqrt(0.25 + 0.09), 1e-12);
}

TEST_F(ConfigurationFiles, RoundTripIsBitwise)
{
    const auto ref = io::read_configuration(reference_dir + "/conf_N500_contacts.txt");
    const std::string path = (dir_ / "round.txt").string();
    io::write_configuration(path, ref);
    expect_same(ref, io::read_configuration(path));

    // Values that need all 17 digits, a leading-space comment and an empty one.
    io::Configuration c;
    c.lx = 100.0 / 3.0;
    c.ly = std::nextafter(10.0, 11.0);
    c.lz = 0.1 * 77;
    c.position.resize(3, 2);
    c.position.col(0) << 0.0, std::nextafter(0.3, 0.0), 1.0 / 3.0;
    c.position.col(1) << 12.0 + 1.0 / 7.0, 1e-300, 5.1;
    c.radius.resize(2);
    c.radius << 1.0, 1.0 + 1.0 / 3.0;
    c.comments = {"first", " indented", "", "# hash"};
    io::write_configuration(path, c);
    expect_same(c, io::read_configuration(path, 10.0));

    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, "# first");
}

TEST_F(ConfigurationFiles, WriteIsAtomic)
{
    const auto ref = io::read_configuration(reference_dir + "/conf_N500_phi054.txt");
    const std::string path = (dir_ / "atomic.txt").string();
    io::write_configuration(path, ref);
    EXPECT_FALSE(fs::exists(path + ".tmp"));

    // A second write replaces the file whole.
    io::write_configuration(path, ref);
    expect_same(ref, io::read_configuration(path));

    // An unwritable destination throws and leaves nothing behind.
    const std::string bad = (dir_ / "missing_dir" / "c.txt").string();
    EXPECT_THROW(io::write_configuration(bad, ref), model::Error);
    EXPECT_FALSE(fs::exists(bad));
    EXPECT_FALSE(fs::exists(bad + ".tmp"));

    // Inconsistent sizes and multi-line comments are refused before anything is written.
    auto broken = ref;
    broken.radius.conservativeResize(3);
    EXPECT_THROW(io::write_configuration((dir_ / "b.txt").string(), broken), model::Error);
    auto multiline = ref;
    multiline.comments.push_back("two\nlines");
    EXPECT_THROW(io::write_configuration((dir_ / "m.txt").string(), multiline), model::Error);
    EXPECT_FALSE(fs::exists(dir_ / "b.txt"));
    EXPECT_FALSE(fs::exists(dir_ / "m.txt.tmp"));
}

TEST_F(ConfigurationFiles, CommentsBlankLinesAndLineEndings)
{
    const auto path = file("c.txt", "#  two spaces\n#x\n\n   \n# \r\n10 10 10\r\n\n1 1 1 1\r\n"
                                    "+5 5\t5 1\n# trailing comment\n9 9 9 1");
    const auto c = io::read_configuration(path);
    ASSERT_EQ(c.size(), 3u);
    EXPECT_EQ(c.comments,
              (std::vector<std::string>{" two spaces", "x", "", "trailing comment"}));
    EXPECT_EQ(c.position(0, 1), 5.0);
    EXPECT_EQ(c.position(2, 2), 9.0);
}

TEST_F(ConfigurationFiles, RejectsAMissingFile)
{
    const std::string path = (dir_ / "nope.txt").string();
    EXPECT_EQ(error_of(path), path + ": cannot open for reading (No such file or directory)");
}

TEST_F(ConfigurationFiles, RejectsAWrongFieldCount)
{
    const auto path = file("conf.txt", "# a\n# b\n10 10 10\n1 1 1 1\n5 5 5\n");
    EXPECT_EQ(error_of(path), path + ":5: expected 4 numbers \"x y z radius\", got 3");

    const auto extra = file("extra.txt", box10 + "8 8 8 1 junk\n");
    EXPECT_EQ(error_of(extra), extra + ":5: expected 4 numbers \"x y z radius\", got 5");

    const auto bad_box = file("box.txt", "10 10\n1 1 1 1\n5 5 5 1\n");
    EXPECT_EQ(error_of(bad_box).rfind(bad_box + ":1: expected 3 numbers \"Lx Ly Lz\"", 0), 0u);
}

TEST_F(ConfigurationFiles, RejectsANonPositiveRadius)
{
    const auto path = file("conf.txt", box10 + "\n\n\n\n8 8 8 -1\n");
    EXPECT_EQ(error_of(path), path + ":9: radius = -1 is out of range; expected radius > 0");
    const auto zero = file("zero.txt", box10 + "8 8 8 0\n");
    EXPECT_EQ(error_of(zero), zero + ":5: radius = 0 is out of range; expected radius > 0");
}

TEST_F(ConfigurationFiles, RejectsNonNumbersNonFiniteValuesAndTrailingJunk)
{
    const auto word = file("word.txt", box10 + "8 abc 8 1\n");
    EXPECT_EQ(error_of(word),
              word + ":5: y = \"abc\" is not a number; expected a finite decimal number");

    const auto trailing = file("trailing.txt", box10 + "8 8 8.5x 1\n");
    EXPECT_EQ(error_of(trailing), trailing + ":5: z = \"8.5x\" is not a number (trailing \"x\"); "
                                             "expected a finite decimal number");

    const auto nan = file("nan.txt", box10 + "nan 8 8 1\n");
    EXPECT_EQ(error_of(nan), nan + ":5: x = nan is not finite; expected a finite decimal number");

    const auto inf = file("inf.txt", "10 inf 10\n1 1 1 1\n5 5 5 1\n");
    EXPECT_EQ(error_of(inf), inf + ":1: Ly = inf is not finite; expected a finite decimal number");

    const auto huge = file("huge.txt", box10 + "8 8 8 1e999\n");
    EXPECT_NE(error_of(huge).find(":5: radius = \"1e999\" is out of the range of a double"),
              std::string::npos);

    const auto plus_minus = file("pm.txt", box10 + "8 8 +-8 1\n");
    EXPECT_NE(error_of(plus_minus).find(":5: z = \"+-8\" is not a number"), std::string::npos);
}

TEST_F(ConfigurationFiles, RejectsBinaryJunk)
{
    const auto ctrl = file("ctrl.txt", box10 + "8 8 8 1\x01\n");
    EXPECT_EQ(error_of(ctrl), ctrl + ":5: non-printable byte 0x01 at column 8; "
                                     "expected a text configuration file");

    static const char with_nul[] = "# ok\n10 10 10\n1 1 1 1\n5 5 \0 5 1\n";
    const auto nul = file("nul.txt", std::string(with_nul, sizeof with_nul - 1));
    EXPECT_NE(error_of(nul).find(nul + ":4: non-printable byte 0x00"), std::string::npos);

    // A long run of bytes with no newline is refused without reading it all into one line.
    const auto blob = file("blob.bin", std::string(100000, '\xff'));
    EXPECT_NE(error_of(blob).find(blob + ":1: line longer than"), std::string::npos);

    // Bytes above 0x7f in a data line are reported escaped.
    const auto high = file("high.txt", box10 + "8 8 \xc3\xa9 1\n");
    EXPECT_NE(error_of(high).find("z = \"\\xc3\\xa9\" is not a number"), std::string::npos);
}

TEST_F(ConfigurationFiles, RejectsFewerThanTwoParticles)
{
    const auto one = file("one.txt", "10 10 10\n1 1 1 1\n");
    EXPECT_EQ(error_of(one), one + ": 1 particle; expected at least 2");
    const auto none = file("none.txt", "# c\n10 10 10\n\n");
    EXPECT_EQ(error_of(none), none + ": 0 particles; expected at least 2");
}

TEST_F(ConfigurationFiles, RejectsAMissingBoxLine)
{
    const auto empty = file("empty.txt", "");
    EXPECT_EQ(error_of(empty), empty + ": no box line \"Lx Ly Lz\"; the file holds only comments "
                                       "and blank lines");
    const auto comments = file("comments.txt", "# only\n\n# comments\n");
    EXPECT_NE(error_of(comments).find(": no box line"), std::string::npos);

    // A file that starts with particles has its first particle taken for the box line.
    const auto no_box = file("nobox.txt", "1 1 1 1\n5 5 5 1\n");
    EXPECT_NE(error_of(no_box).find(no_box + ":1: expected 3 numbers \"Lx Ly Lz\""),
              std::string::npos);
}

TEST_F(ConfigurationFiles, RejectsNonPositiveBoxEdges)
{
    const auto zero = file("zero.txt", "10 0 10\n1 1 1 1\n5 5 5 1\n");
    EXPECT_EQ(error_of(zero), zero + ":1: Ly = 0 is out of range; expected Ly > 0");
    const auto negative = file("neg.txt", "# c\n10 10 -3\n1 1 1 1\n5 5 5 1\n");
    EXPECT_EQ(error_of(negative), negative + ":2: Lz = -3 is out of range; expected Lz > 0");

    // An edge shorter than a diameter would make a particle overlap its own image.
    const auto tiny = file("tiny.txt", "10 10 1.5\n1 1 1 1\n5 5 0.5 1\n");
    EXPECT_NE(error_of(tiny).find(tiny + ": Lz = 1.5 is smaller than the largest diameter 2"),
              std::string::npos);
}

TEST_F(ConfigurationFiles, RejectsParticlesOutsideTheBox)
{
    const auto beyond = file("beyond.txt", box10 + "8 10.5 8 1\n");
    EXPECT_EQ(error_of(beyond), beyond + ":5: particle 2: y = 10.5 is outside the box; "
                                         "expected 0 <= y < Ly = 10");
    const auto negative = file("neg.txt", box10 + "8 8 -0.5 1\n");
    EXPECT_EQ(error_of(negative), negative + ":5: particle 2: z = -0.5 is outside the box; "
                                             "expected 0 <= z < Lz = 10");

    // Rounding at the faces is tolerated (1e-9 L).
    const auto rounding = file("round.txt", box10 + "-1e-9 8 10.000000009 1\n");
    EXPECT_EQ(error_of(rounding), "");
}

TEST_F(ConfigurationFiles, RejectsDeepOverlapsThroughThePeriodicFaces)
{
    const auto path = file("overlap.txt", "10 10 10\n5 5 5 1\n0.2 3 3 1\n9.6 3.5 3 1\n");
    // Minimum image: dx = 0.6, dy = 0.5, r = 0.781, overlap = 1.219 a.
    const std::string msg = error_of(path);
    EXPECT_EQ(msg.rfind(path + ": particles 1 (line 3) and 2 (line 4) overlap by 1.21", 0), 0u) << msg;
    EXPECT_NE(msg.find("expected at most max_overlap = 0.1 x the smaller radius (1 pair exceeds it)"),
              std::string::npos) << msg;

    // The allowance is relative to the smaller radius of the pair.
    const auto mixed = file("mixed.txt", "20 20 20\n5 5 5 1\n10 10 10 3\n10 10 13.5 1.2\n");
    EXPECT_NE(error_of(mixed, 0.5).find("particles 1 (line 3) and 2 (line 4) overlap by 0.7"),
              std::string::npos);
    EXPECT_EQ(error_of(mixed, 0.6), "");
}

TEST_F(ConfigurationFiles, RequiresTheSmallestRadiusToBeOne)
{
    const auto path = file("radii.txt", "20 20 20\n5 5 5 2\n10 10 10 3\n");
    EXPECT_EQ(error_of(path), path + ":2: the smallest radius is 2 (particle 0); expected 1, since "
                                     "lengths are in units of the smaller radius a");
    const auto close = file("close.txt", "20 20 20\n5 5 5 1.0000000001\n10 10 10 1.4\n");
    EXPECT_EQ(error_of(close), "");
}

TEST_F(ConfigurationFiles, RejectsMoreThanTenMillionParticles)
{
    // 10^7 + 1 identical short lines: the reader stops at the first line over the limit,
    // before any overlap check.
    const std::string path = (dir_ / "huge.txt").string();
    {
        std::ofstream out(path, std::ios::binary);
        out << "10 10 10\n";
        const std::string block = [] {
            std::string b;
            for (int k = 0; k < 10000; ++k) b += "1 1 1 1\n";
            return b;
        }();
        for (int k = 0; k < 1000; ++k) out << block;
        out << "1 1 1 1\n";
    }
    EXPECT_EQ(error_of(path), path + ":10000002: more than 10000000 particle lines; expected at "
                                     "most 10^7 particles");
}

TEST_F(ConfigurationFiles, RejectsAnInvalidOverlapAllowance)
{
    const auto path = file("ok.txt", box10);
    EXPECT_NE(error_of(path, -1).find("max_overlap = -1 is out of range"), std::string::npos);
    EXPECT_EQ(error_of(path, 0.0), "");
}

// Found by the bad-input corpus: a 1e150 box made a cell list of 10^12 cells (std::bad_alloc).
TEST_F(ConfigurationFiles, RejectsABoxEdgeAboveAMillionRadii)
{
    const auto path = file("huge.txt", "1e150 1e150 2\n0 0 0 1\n5 5 0 1\n");
    EXPECT_EQ(error_of(path), path + ":1: Lx = 1e150 is out of range; expected Lx <= 1e+06 (positions "
                                     "would lose their resolution)");
    EXPECT_EQ(error_of(file("flat.txt", "1e6 1e6 2\n0 0 0 1\n5 5 0 1\n")), "");
}

TEST(Configuration, MaxSurfaceOverlapOfAHugeSparseBoxNeedsNoHugeCellList)
{
    io::Configuration c;
    c.lx = c.ly = 1e150;
    c.lz = 2;
    c.position.resize(3, 2);
    c.position << 0, 2.5, 0, 0, 0, 0;  // x = 0 and 2.5: a gap of 0.5
    c.radius.setOnes(2);
    EXPECT_DOUBLE_EQ(io::max_surface_overlap(c), -0.5);
}

}  // namespace
