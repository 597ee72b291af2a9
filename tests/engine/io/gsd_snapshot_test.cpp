// gsd_snapshot_test.cpp: the lattice split for HOOMD boxes (B = Q R, Q a rotation, R upper
// triangular with a positive diagonal) on sheared and Kraynik-Reinelt-like lattices, positions
// taken into the cell, and a GSD file cut back for a resume keeps whole frames.
#include "engine/io/gsd_file.hpp"
#include "engine/io/gsd_snapshot.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

void expect_split(const Eigen::Matrix3d& b)
{
    const io::LatticeSplit s = io::split_lattice(b);
    EXPECT_LT((s.rotation * s.triangular - b).cwiseAbs().maxCoeff(), 1e-12 * b.cwiseAbs().maxCoeff());
    EXPECT_LT((s.rotation.transpose() * s.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(s.rotation.determinant(), 1.0, 1e-14) << "a rotation, not a reflection";
    for (int r = 0; r < 3; ++r) {
        EXPECT_GT(s.triangular(r, r), 0);
        for (int c = 0; c < r; ++c) EXPECT_EQ(s.triangular(r, c), 0);
    }
}

TEST(GsdSnapshot, TheLatticeSplitsIntoARotationAndAnUpperTriangularBox)
{
    Eigen::Matrix3d shear;   // Lees-Edwards at strain 0.5: a2 tilted along x
    shear << 10, 2.5, 0, 0, 5, 0, 0, 0, 4;
    expect_split(shear);
    const io::LatticeSplit s = io::split_lattice(shear);
    EXPECT_LT((s.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15) << "the shear cell is the box";
    Eigen::Matrix3d kr;   // a Kraynik-Reinelt lattice: both in-plane vectors tilted
    kr << 6.1, -2.3, 0, 1.7, 4.4, 0, 0, 0, 3;
    expect_split(kr);
}

TEST(GsdSnapshot, PositionsAreTakenIntoTheCell)
{
    Eigen::Matrix3d b;
    b << 10, 2.5, 0, 0, 5, 0, 0, 0, 4;
    const Eigen::Matrix3d inverse = b.inverse();
    for (const Eigen::Vector3d& x : {Eigen::Vector3d(-3, 7, 9), Eigen::Vector3d(12.4, -0.1, 0), Eigen::Vector3d(10, 5, 4)}) {
        for (const double low : {0.0, -0.5}) {
            const Eigen::Vector3d y = io::into_cell(b, inverse, x, low);
            const Eigen::Vector3d f = inverse * y, d = inverse * (y - x);
            for (int k = 0; k < 3; ++k) {
                EXPECT_GE(f[k], low - 1e-12);
                EXPECT_LT(f[k], low + 1);
                EXPECT_NEAR(d[k], std::round(d[k]), 1e-12) << "the same point of the lattice";
            }
        }
    }
}

TEST(GsdFile, ReopenedForAResumeItKeepsTheFirstFramesAndAppendsAfterThem)
{
    const std::string path = (std::filesystem::temp_directory_path() / "suspflow_gsd_file_test.gsd").string();
    const auto frame = [](std::uint64_t k) {
        io::GsdChunk c{"value", io::GsdChunk::uint64, 1, 1, std::string(8, '\0')};
        std::memcpy(c.bytes.data(), &k, 8);
        return std::vector<io::GsdChunk>{c};
    };
    const auto bytes = [&] {
        std::ifstream in(path, std::ios::binary);
        std::ostringstream s;
        s << in.rdbuf();
        return s.str();
    };
    {   // 300 frames: the index of 128 entries is moved twice
        io::GsdFile f(path, {"value"}, "test", 1);
        for (std::uint64_t k = 0; k < 300; ++k) f.append(frame(k));
    }
    const std::string whole = bytes();
    {
        io::GsdFile f(path, {"value"}, "test", 1);
        for (std::uint64_t k = 0; k < 200; ++k) f.append(frame(k));
    }
    {
        io::GsdFile f(path, {"value"}, "test", 1, 150);   // a resume from the 150th frame
        EXPECT_EQ(f.frames(), 150u);
        for (std::uint64_t k = 150; k < 300; ++k) f.append(frame(k));
    }
    EXPECT_EQ(bytes().size(), whole.size());
    EXPECT_TRUE(bytes() == whole) << "cut back and continued, the file is the uninterrupted one";
    EXPECT_THROW(io::GsdFile(path, {"other"}, "test", 1, 10), std::exception);
    std::filesystem::remove(path);
}

}  // namespace
