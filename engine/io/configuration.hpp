// configuration.hpp: the plain-text configuration format read and written by the apps.
// Lines starting with '#' are comments (the generator records its parameters there), then
// one line "Lx Ly Lz" (x flow, y gradient/compression, z vorticity/neutral), then one line
// per particle "x y z radius", all in units of the smaller radius a.  A configuration always
// describes the undeformed, orthogonal cell.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace io {

struct Configuration {
    double lx = 0, ly = 0, lz = 0;
    Eigen::Matrix3Xd position;      // 3 x N
    Eigen::VectorXd radius;         // N
    std::vector<std::string> comments;  // without the leading '#'

    std::size_t size() const { return static_cast<std::size_t>(radius.size()); }
};

// Reads and validates a configuration; throws model::Error naming the file and line
// (unreadable file, wrong field count, non-numeric or non-finite values, a box edge outside
// (0, 1e6], radius <= 0, fewer than 2 particles, particles outside the box, overlaps deeper
// than max_overlap * a).
Configuration read_configuration(const std::string& path, double max_overlap = 0.1);

// The same checks on text already in memory; `source` names it in messages (a file name or
// a label such as "<fuzz>").
Configuration parse_configuration_text(const std::string& text, const std::string& source,
                                       double max_overlap = 0.1);

// Writes atomically (temporary file, flush, rename) with 17 significant digits.
void write_configuration(const std::string& path, const Configuration& config);

// The deepest surface overlap max(a_i + a_j - r) over all pairs, minimum image in the
// orthogonal periodic box, in units of a.  Positive: the deepest overlap; negative: no pair
// overlaps and the value is minus the smallest surface gap, counting only gaps below 1 a
// (-1 when no two surfaces are that close).  Cell list, O(N).
double max_surface_overlap(const Configuration& config);

}  // namespace io
