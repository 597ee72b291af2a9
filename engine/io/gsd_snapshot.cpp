#include "engine/io/gsd_snapshot.hpp"

#include <Eigen/LU>

#include <cmath>
#include <cstring>

namespace io {

namespace {

template <class T>
GsdChunk chunk(const std::string& name, GsdChunk::Type type, std::uint64_t n, std::uint32_t m, const std::vector<T>& values)
{
    GsdChunk c{name, type, n, m, std::string(values.size() * sizeof(T), '\0')};
    std::memcpy(c.bytes.data(), values.data(), c.bytes.size());
    return c;
}

}  // namespace

LatticeSplit split_lattice(const Eigen::Matrix3d& basis)
{
    // Gram-Schmidt on a1, a2, a3: Q's columns are the orthonormal frame, R the coefficients.
    LatticeSplit s;
    s.rotation.setZero();
    s.triangular.setZero();
    for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d v = basis.col(c);
        for (int k = 0; k < c; ++k) {
            s.triangular(k, c) = s.rotation.col(k).dot(basis.col(c));
            v -= s.triangular(k, c) * s.rotation.col(k);
        }
        s.triangular(c, c) = v.norm();
        s.rotation.col(c) = v / s.triangular(c, c);
    }
    return s;
}

Eigen::Vector3d into_cell(const Eigen::Matrix3d& basis, const Eigen::Matrix3d& inverse, const Eigen::Vector3d& x, double low)
{
    Eigen::Vector3d f = inverse * x;
    for (int d = 0; d < 3; ++d) {
        f[d] -= std::floor(f[d] - low);
        if (f[d] >= low + 1) f[d] = low;   // round-off at the upper face
    }
    return basis * f;
}

std::vector<std::string> gsd_snapshot_names()
{
    return {"configuration/step", "configuration/box", "particles/N", "particles/types", "particles/typeid",
            "particles/position", "particles/diameter", "log/suspflow/strain", "log/suspflow/lattice",
            "log/suspflow/rotation"};
}

std::vector<GsdChunk> gsd_snapshot(const components::World& world)
{
    const auto n = static_cast<std::uint32_t>(world.particles.size());
    const Eigen::Matrix3d& b = world.cell.basis;
    const LatticeSplit split = split_lattice(b);
    const Eigen::Matrix3d& r = split.triangular;
    const Eigen::Matrix3d r_inverse = r.inverse();
    const std::vector<float> box = {static_cast<float>(r(0, 0)), static_cast<float>(r(1, 1)), static_cast<float>(r(2, 2)),
                                    static_cast<float>(r(0, 1) / r(1, 1)), static_cast<float>(r(0, 2) / r(2, 2)),
                                    static_cast<float>(r(1, 2) / r(2, 2))};
    const Eigen::Vector3d centre = r * Eigen::Vector3d::Constant(0.5);   // HOOMD boxes are centred on the origin
    std::vector<float> position(3 * static_cast<std::size_t>(n)), diameter(n);
    std::vector<std::uint32_t> typeid_(n);
    for (std::uint32_t k = 0; k < n; ++k) {
        const Eigen::Vector3d x = into_cell(r, r_inverse, split.rotation.transpose() * world.particles.position.col(k), 0.0) - centre;
        for (int d = 0; d < 3; ++d) position[3 * k + static_cast<std::uint32_t>(d)] = static_cast<float>(x[d]);
        diameter[k] = static_cast<float>(2 * world.particles.radius[k]);
        typeid_[k] = world.particles.species[k] ? 1u : 0u;
    }
    std::vector<double> lattice(9), rotation(9);   // row-major 3 x 3, the vectors as columns
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            lattice[static_cast<std::size_t>(3 * i + j)] = b(i, j);
            rotation[static_cast<std::size_t>(3 * i + j)] = split.rotation(i, j);
        }
    return {chunk("configuration/step", GsdChunk::uint64, 1, 1, std::vector<std::uint64_t>{static_cast<std::uint64_t>(world.clock.step)}),
            chunk("configuration/box", GsdChunk::float32, 6, 1, box),
            chunk("particles/N", GsdChunk::uint32, 1, 1, std::vector<std::uint32_t>{n}),
            chunk("particles/types", GsdChunk::int8, 2, 2, std::vector<char>{'A', '\0', 'B', '\0'}),
            chunk("particles/typeid", GsdChunk::uint32, n, 1, typeid_),
            chunk("particles/position", GsdChunk::float32, n, 3, position),
            chunk("particles/diameter", GsdChunk::float32, n, 1, diameter),
            chunk("log/suspflow/strain", GsdChunk::float64, 1, 1, std::vector<double>{world.clock.time}),
            chunk("log/suspflow/lattice", GsdChunk::float64, 3, 3, lattice),
            chunk("log/suspflow/rotation", GsdChunk::float64, 3, 3, rotation)};
}

}  // namespace io
