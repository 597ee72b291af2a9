// box_cell_list.hpp: a cell list of N points in an orthogonal periodic box (lx, ly, lz), with
// cells at least a given size; for a point i it visits every point of i's cell and of the
// distinct neighbour cells once, in a fixed order (cells as listed, points by index).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace model {

// How a coordinate x on an axis of length L with nc cells becomes a cell index.
enum class Binning {
    periodic,  // floor(x / L * nc) modulo nc: any x, outside images fold back into the box
    clamped,   // (int)(x / L * nc) clamped to [0, nc - 1]: x already wrapped into [0, L]
};

class BoxCellList {
public:
    // xyz holds x, y, z of each point in turn (3 N values).  Cells per axis:
    // max(1, min(max_cells_per_axis, floor(L / min_cell_size))).
    BoxCellList(std::array<double, 3> box, std::span<const double> xyz, double min_cell_size,
                Binning binning,
                double max_cells_per_axis = std::numeric_limits<int>::max())
    {
        const std::size_t n = xyz.size() / 3;
        for (int d = 0; d < 3; ++d)
            nc_[d] = std::max(1, static_cast<int>(std::min(max_cells_per_axis,
                                                            std::floor(box[d] / min_cell_size))));
        const std::size_t ncell = static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2];

        // Counting sort of the points into cells; within a cell points stay in index order.
        cell_of_.resize(n);
        start_.assign(ncell + 1, 0);
        members_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            std::array<int, 3> k{};
            for (int d = 0; d < 3; ++d) {
                const double t = xyz[3 * i + d] / box[d] * nc_[d];
                if (binning == Binning::periodic) {
                    const int f = static_cast<int>(std::floor(t));
                    k[d] = ((f % nc_[d]) + nc_[d]) % nc_[d];
                } else {
                    k[d] = std::clamp(static_cast<int>(t), 0, nc_[d] - 1);
                }
            }
            cell_of_[i] = linear(k[0], k[1], k[2]);
            ++start_[cell_of_[i] + 1];
        }
        for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
        std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
        for (std::size_t i = 0; i < n; ++i) members_[fill[cell_of_[i]]++] = i;
    }

    // Calls f(j) for every point j (i itself included) in i's cell and its distinct
    // neighbour cells, each once: cells in the order x, y, z nested, each axis visiting
    // c - 1, c, c + 1 modulo nc (fewer when nc < 3); points by index within a cell.
    template <class F>
    void for_each_candidate(std::size_t i, F&& f) const
    {
        const std::size_t idx = cell_of_[i];
        const int kx = static_cast<int>(idx / (static_cast<std::size_t>(nc_[1]) * nc_[2]));
        const int ky = static_cast<int>((idx / nc_[2]) % nc_[1]);
        const int kz = static_cast<int>(idx % nc_[2]);
        std::array<int, 3> nx{}, ny{}, nz{};
        const int cx = axis_neighbours(0, kx, nx);
        const int cy = axis_neighbours(1, ky, ny);
        const int cz = axis_neighbours(2, kz, nz);
        for (int a = 0; a < cx; ++a)
            for (int b = 0; b < cy; ++b)
                for (int e = 0; e < cz; ++e) {
                    const std::size_t cell = linear(nx[a], ny[b], nz[e]);
                    for (std::size_t m = start_[cell]; m < start_[cell + 1]; ++m) f(members_[m]);
                }
    }

private:
    std::size_t linear(int a, int b, int c) const
    {
        return (static_cast<std::size_t>(a) * nc_[1] + b) * nc_[2] + c;
    }

    // Distinct neighbour cells along axis d of cell k: k-1, k, k+1 modulo nc.
    int axis_neighbours(int d, int k, std::array<int, 3>& out) const
    {
        int count = 0;
        for (int o = -1; o <= 1; ++o) {
            const int m = ((k + o) % nc_[d] + nc_[d]) % nc_[d];
            if (std::find(out.begin(), out.begin() + count, m) == out.begin() + count)
                out[count++] = m;
        }
        return count;
    }

    std::array<int, 3> nc_{};
    std::vector<std::size_t> cell_of_, start_, members_;
};

}  // namespace model
